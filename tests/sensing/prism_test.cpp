// Both prism constructions: from a camera view (sensing/view_prism.hpp) and from a cloud (geometry/prism.hpp).
#include <catch2/catch.hpp>

#include "clutterest/geometry/mesh_distance.hpp"
#include "clutterest/geometry/prism.hpp"
#include "clutterest/sensing/view_prism.hpp"

using namespace clutterest;

namespace {

// Depth image of an axis-aligned box seen by the camera (exact ray-box intersection).
DepthImage raycast_box(const Camera& cam, const Vec3& lo, const Vec3& hi) {
  DepthImage depth(cam.intrinsics.width, cam.intrinsics.height, 0.0f);
  const Vec3 o = cam.camera_to_world.translation();
  for (int v = 0; v < depth.height; ++v)
    for (int u = 0; u < depth.width; ++u) {
      const Vec3 dc = cam.unproject(float(u), float(v), 1.0f);  // camera z = 1
      const Vec3 d = cam.camera_to_world.linear() * dc;
      float t0 = 0, t1 = 1e9f;
      bool hit = true;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(d[k]) < 1e-12f) {
          if (o[k] < lo[k] || o[k] > hi[k]) hit = false;
          continue;
        }
        float a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
      }
      if (hit && t0 <= t1) depth(u, v) = t0;  // depth along the optical axis (dc.z = 1)
    }
  return depth;
}

float box_surface_distance(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  const Vec3 q = p.cwiseMax(lo).cwiseMin(hi);
  if ((q - p).norm() > 0) return (q - p).norm();
  return std::min((p - lo).minCoeff(), (hi - p).minCoeff());
}

}  // namespace

TEST_CASE("the image prism of a box lies on the box and closes its bottom") {
  const Camera cam = Camera::top_down();
  const Vec3 lo(0.10f, -0.05f, 0.0f), hi(0.16f, 0.03f, 0.12f);
  const DepthImage depth = raycast_box(cam, lo, hi);
  Image<std::uint8_t> mask(depth.width, depth.height, 0);
  for (std::size_t i = 0; i < depth.data.size(); ++i) mask.data[i] = depth.data[i] > 0;
  const PrismSurface prism = extruded_prism(depth, mask, cam);
  const Cloud top = prism.part(PrismPart::top), walls = prism.part(PrismPart::wall),
              bottom = prism.part(PrismPart::bottom);
  REQUIRE(top.cols() > 1000);
  REQUIRE(walls.cols() > 100);
  REQUIRE(bottom.cols() == top.cols());
  for (Eigen::Index i = 0; i < top.cols(); ++i) REQUIRE(box_surface_distance(top.col(i), lo, hi) < 1e-4f);
  const float pixel = 1.0f / cam.intrinsics.fx;  // pixel footprint at 1 m
  for (Eigen::Index i = 0; i < walls.cols(); ++i) {
    REQUIRE(box_surface_distance(walls.col(i), lo, hi) < 1.5f * pixel);
    REQUIRE(walls(2, i) > 0.0f);
    REQUIRE(walls(2, i) < hi.z());
  }
  for (Eigen::Index i = 0; i < bottom.cols(); ++i) {
    REQUIRE(bottom(2, i) == 0.0f);
    REQUIRE(box_surface_distance(bottom.col(i), lo, hi) < 1e-4f);
  }
  // The rim of the far side (seen at an angle) is at the box top, the walls reach the table.
  CHECK(walls.row(2).minCoeff() < 2.0f * pixel);
  CHECK(walls.row(2).maxCoeff() > hi.z() - 2.0f * pixel);
  // depth_fraction runs from 0 (top) to 1 (bottom).
  for (Eigen::Index i = 0; i < prism.size(); ++i) {
    REQUIRE(prism.depth_fraction[i] >= 0.0f);
    REQUIRE(prism.depth_fraction[i] <= 1.0f);
  }
}

TEST_CASE("the cloud prism of a box covers its walls and footprint") {
  const Camera cam = Camera::top_down();
  const Vec3 lo(-0.04f, -0.03f, 0.0f), hi(0.04f, 0.05f, 0.09f);
  const DepthImage depth = raycast_box(cam, lo, hi);
  const Cloud visible = depth_to_cloud(depth, cam);
  const PrismSurface prism = extruded_prism(visible);
  const Cloud walls = prism.part(PrismPart::wall), bottom = prism.part(PrismPart::bottom);
  REQUIRE(prism.part(PrismPart::top).cols() == visible.cols());
  REQUIRE(walls.cols() > 100);
  const float cell = CloudPrismSettings{}.cell;
  for (Eigen::Index i = 0; i < walls.cols(); ++i) REQUIRE(box_surface_distance(walls.col(i), lo, hi) < 1.5f * cell);
  for (Eigen::Index i = 0; i < bottom.cols(); ++i) {
    REQUIRE(bottom(2, i) == 0.0f);
    REQUIRE(box_surface_distance(bottom.col(i), lo, hi) < 1.0f * cell);
  }
  // The footprint covers the box's bottom face: area ~ number of cells x cell^2.
  const float area = float(bottom.cols()) * cell * cell;
  CHECK(area == Approx((hi.x() - lo.x()) * (hi.y() - lo.y())).epsilon(0.1));
  // Every point of the true bottom face has a footprint point within a cell.
  for (float x = lo.x() + 0.002f; x < hi.x(); x += 0.01f)
    for (float y = lo.y() + 0.002f; y < hi.y(); y += 0.01f) {
      const float d = (bottom.colwise() - Vec3(x, y, 0)).colwise().norm().minCoeff();
      REQUIRE(d < cell);
    }
}

TEST_CASE("prism construction rejects bad input") {
  const Camera cam = Camera::top_down();
  DepthImage depth(cam.intrinsics.width, cam.intrinsics.height, 0.0f);
  Image<std::uint8_t> mask(depth.width, depth.height, 1);
  CHECK_THROWS_AS(extruded_prism(depth, mask, cam), Error);  // no valid depth
  CHECK_THROWS_AS(extruded_prism(Cloud(3, 0)), Error);
  Cloud bad = Cloud::Zero(3, 4);
  bad(0, 1) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(extruded_prism(bad), Error);
  Image<std::uint8_t> small(4, 4, 1);
  CHECK_THROWS_AS(extruded_prism(depth, small, cam), Error);
}
