#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "clutterest/geometry/mesh_topology.hpp"
#include "clutterest/objects/primitives.hpp"
#include "clutterest/sensing/rasterizer.hpp"

using namespace clutterest;

namespace {

// A small top-down camera (160 x 160, the default's field of view) keeps the brute-force
// reference cheap.
Camera small_camera(float height = 1.0f) {
  Camera c = Camera::top_down(height);
  c.intrinsics = CameraIntrinsics{160, 160, 150.0f, 150.0f, 79.5f, 79.5f};
  return c;
}

TriangleMesh box_at(const Vec3& size, const Vec3& centre, float yaw = 0.0f) {
  return transformed(make_box(size), pose_from_xyz_yaw(centre, yaw));
}

struct Hit {
  double z = std::numeric_limits<double>::infinity();
  int id = -1;        // -1: nothing
  double margin = 0;  // smallest barycentric coordinate of the hit (0 on an edge)
};

// Reference: the nearest ray-triangle intersection (Moeller-Trumbore, double) through every pixel
// centre, over all meshes and the table.
Image<Hit> ray_cast(const Camera& cam, const std::vector<TriangleMesh>& meshes, float table_half_extent,
                    double near_plane = 0.01) {
  std::vector<TriangleMesh> all = meshes;
  const float e = table_half_extent;
  TriangleMesh table;
  table.vertices.resize(3, 4);
  table.vertices << -e, e, e, -e, -e, -e, e, e, 0, 0, 0, 0;
  table.faces.resize(3, 2);
  table.faces << 0, 0, 1, 2, 2, 3;
  all.push_back(table);
  const Pose w2c = cam.camera_to_world.inverse(Eigen::Isometry);
  const auto& k = cam.intrinsics;
  Image<Hit> out(k.width, k.height);
  for (std::size_t m = 0; m < all.size(); ++m) {
    const int id = m + 1 == all.size() ? 0 : static_cast<int>(m) + 1;
    const Eigen::Matrix3Xd v = (w2c * all[m].vertices).cast<double>();
    for (Eigen::Index f = 0; f < all[m].num_faces(); ++f) {
      const Eigen::Vector3d a = v.col(all[m].faces(0, f)), b = v.col(all[m].faces(1, f)), c = v.col(all[m].faces(2, f));
      const Eigen::Vector3d e1 = b - a, e2 = c - a;
      for (int y = 0; y < k.height; ++y) {
        for (int x = 0; x < k.width; ++x) {
          const Eigen::Vector3d d((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1.0);
          const Eigen::Vector3d pv = d.cross(e2);
          const double det = e1.dot(pv);
          if (std::abs(det) < 1e-15) continue;
          const Eigen::Vector3d tv = -a;
          const double u = tv.dot(pv) / det;
          if (u < 0 || u > 1) continue;
          const Eigen::Vector3d qv = tv.cross(e1);
          const double w = d.dot(qv) / det;
          if (w < 0 || u + w > 1) continue;
          const double t = e2.dot(qv) / det;  // = z, since d.z = 1
          if (t > near_plane && t < out(x, y).z) out(x, y) = Hit{t, id, std::min({u, w, 1.0 - u - w})};
        }
      }
    }
  }
  return out;
}

// Compares a render with the reference: equal ids except on silhouettes (a pixel whose 3 x 3
// neighbourhood has several reference ids), and depth equal to 1e-5 m wherever ids agree and the
// pixel centre is not within 1e-3 (barycentric) of a triangle edge, 1e-3 m on edges (where the
// coverage of snapped vertices may pick the neighbouring face of a crease).
void compare_with_reference(const RenderedFrame& frame, const Image<Hit>& ref) {
  int mismatched = 0, compared = 0;
  double max_depth_error = 0.0, max_edge_error = 0.0;
  for (int y = 0; y < ref.height; ++y) {
    for (int x = 0; x < ref.width; ++x) {
      const Hit& h = ref(x, y);
      const bool rendered = frame.depth(x, y) > 0.0f;
      const int id = rendered ? frame.mask(x, y) : -1;
      if (id == h.id) {
        if (rendered) {
          const double error = std::abs(frame.depth(x, y) - h.z);
          if (h.margin > 1e-3) {
            max_depth_error = std::max(max_depth_error, error);
            ++compared;
          } else {
            max_edge_error = std::max(max_edge_error, error);
          }
        }
        continue;
      }
      ++mismatched;
      bool silhouette = false;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (ref.contains(x + dx, y + dy) && ref(x + dx, y + dy).id != h.id) silhouette = true;
        }
      }
      INFO("pixel " << x << ", " << y << ": id " << id << " vs reference " << h.id);
      CHECK(silhouette);
    }
  }
  CHECK(compared > 1000);
  CHECK(max_depth_error < 1e-5);
  CHECK(max_edge_error < 1e-3);
  CHECK(mismatched < compared / 100);
}

}  // namespace

TEST_CASE("render: the top face of a box has the analytic depth") {
  const Camera cam = Camera::top_down(1.0f);
  const Vec3 size(0.12f, 0.08f, 0.05f), centre(0.05f, -0.03f, 0.025f);
  const RenderedFrame f = render(cam, {box_at(size, centre, 0.4f)});
  REQUIRE(f.depth.width == 640);
  const Pose inv = pose_from_xyz_yaw(centre, 0.4f).inverse(Eigen::Isometry);
  int top = 0;
  for (int v = 0; v < 640; ++v) {
    for (int u = 0; u < 640; ++u) {
      // Where the pixel ray meets the top plane z = 0.05 (camera 1 m above the table).
      const Vec3 p = cam.camera_to_world * cam.unproject(static_cast<float>(u), static_cast<float>(v), 0.95f);
      const Vec3 local = inv * p;
      const bool inside =
          std::abs(local.x()) < 0.5f * size.x() - 1e-3f && std::abs(local.y()) < 0.5f * size.y() - 1e-3f;
      if (!inside) continue;
      ++top;
      REQUIRE(f.mask(u, v) == 1);
      REQUIRE(std::abs(f.depth(u, v) - 0.95f) < 1e-5f);
    }
  }
  CHECK(top > 3000);
  // The table around it: depth 1 (z = 0), id 0.
  CHECK(f.depth(5, 5) == Approx(1.0f).margin(1e-6));
  CHECK(f.mask(5, 5) == 0);
}

TEST_CASE("render: tilted boxes, a sphere and a cylinder match a brute-force ray caster") {
  const Camera cam = small_camera();
  Pose tilt = Pose::Identity();
  tilt.linear() = (Eigen::AngleAxisf(0.5f, Vec3::UnitX()) * Eigen::AngleAxisf(0.3f, Vec3::UnitY())).toRotationMatrix();
  tilt.translation() = Vec3(-0.12f, 0.1f, 0.08f);
  std::vector<TriangleMesh> meshes{
      transformed(make_box(Vec3(0.1f, 0.07f, 0.05f)), tilt),
      translated(make_sphere(0.05f, 24, 12), Vec3(0.1f, 0.1f, 0.05f)),
      transformed(make_cylinder(0.04f, 0.12f, 24), pose_from_xyz_yaw(Vec3(0.0f, -0.15f, 0.06f), 0.2f)),
      box_at(Vec3(0.06f, 0.06f, 0.2f), Vec3(0.15f, -0.1f, 0.1f), 0.7f)};
  const RenderedFrame f = render(cam, meshes);
  compare_with_reference(f, ray_cast(cam, meshes, 0.6f));
}

TEST_CASE("render: an oblique camera matches the ray caster too") {
  Camera cam = small_camera();
  Pose p = Pose::Identity();
  // Looking down at 45 degrees from the -y side.
  const Vec3 eye(0.0f, -0.6f, 0.6f), target(0.0f, 0.0f, 0.0f);
  const Vec3 z = (target - eye).normalized();
  const Vec3 x = Vec3::UnitX();
  const Vec3 y = z.cross(x);
  p.linear().col(0) = x;
  p.linear().col(1) = y;
  p.linear().col(2) = z;
  p.translation() = eye;
  cam.camera_to_world = p;
  std::vector<TriangleMesh> meshes{box_at(Vec3(0.1f, 0.1f, 0.1f), Vec3(0.0f, 0.0f, 0.05f), 0.3f),
                                   translated(make_sphere(0.04f, 16, 8), Vec3(0.1f, -0.1f, 0.04f))};
  compare_with_reference(render(cam, meshes), ray_cast(cam, meshes, 0.6f));
}

TEST_CASE("render: triangles crossing the near plane and behind the camera are clipped") {
  // Camera 0.3 m above the table; a tall box rises through the camera plane next to it and a
  // second one surrounds a point behind the camera.
  const Camera cam = small_camera(0.3f);
  std::vector<TriangleMesh> meshes{box_at(Vec3(0.1f, 0.1f, 0.6f), Vec3(0.1f, 0.0f, 0.3f)),
                                   box_at(Vec3(0.1f, 0.1f, 0.1f), Vec3(0.0f, 0.0f, 0.6f))};
  const RenderedFrame f = render(cam, meshes);
  compare_with_reference(f, ray_cast(cam, meshes, 0.6f));
  // Nothing behind the camera is drawn.
  for (std::size_t i = 0; i < f.mask.data.size(); ++i) CHECK(f.mask.data[i] != 2);
}

TEST_CASE("render: without back-face culling, inside-out meshes still match the ray caster") {
  const Camera cam = small_camera();
  std::vector<TriangleMesh> meshes{flipped(box_at(Vec3(0.1f, 0.08f, 0.06f), Vec3(0.05f, 0.0f, 0.03f), 0.2f)),
                                   flipped(translated(make_sphere(0.04f, 16, 8), Vec3(-0.1f, 0.05f, 0.04f)))};
  RenderSettings s;
  s.cull_back_faces = false;
  compare_with_reference(render(cam, meshes, {}, s), ray_cast(cam, meshes, 0.6f));
  // With culling, an inside-out box shows its far faces: at its centre, the bottom (z = 0).
  const RenderedFrame culled = render(cam, meshes);
  const Vec3 uvd = cam.project(cam.camera_to_world.inverse(Eigen::Isometry) * Vec3(0.05f, 0.0f, 0.03f));
  const int u = static_cast<int>(std::lround(uvd.x())), v = static_cast<int>(std::lround(uvd.y()));
  CHECK(culled.mask(u, v) == 1);
  CHECK(culled.depth(u, v) == Approx(1.0f).margin(1e-5));
}

TEST_CASE("render: touching boxes are separated exactly in the mask") {
  const Camera cam = Camera::top_down(1.0f);
  // Two boxes sharing the face x = 0.
  const Vec3 size(0.1f, 0.08f, 0.04f);
  const RenderedFrame f =
      render(cam, {box_at(size, Vec3(-0.05f, 0.0f, 0.02f)), box_at(size, Vec3(0.05f, 0.0f, 0.02f))});
  int left = 0, right = 0;
  for (int v = 0; v < 640; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Vec3 p = cam.camera_to_world * cam.unproject(static_cast<float>(u), static_cast<float>(v), 0.96f);
      if (std::abs(p.y()) >= 0.04f - 1e-4f || std::abs(p.x()) >= 0.1f - 1e-4f) continue;
      if (std::abs(p.x()) < 1e-5f) continue;  // on the shared edge either id is right
      const int expected = p.x() < 0.0f ? 1 : 2;
      (expected == 1 ? left : right) += 1;
      REQUIRE(f.mask(u, v) == expected);
      REQUIRE(std::abs(f.depth(u, v) - 0.96f) < 1e-5f);
    }
  }
  CHECK(left > 2000);
  CHECK(left == right);  // mirror-symmetric about the image centre column
}

TEST_CASE("render: a box above another hides it") {
  const Camera cam = Camera::top_down(1.0f);
  const RenderedFrame f = render(cam, {box_at(Vec3(0.1f, 0.1f, 0.05f), Vec3(0, 0, 0.025f)),
                                       box_at(Vec3(0.14f, 0.14f, 0.05f), Vec3(0, 0, 0.125f))});
  int covered = 0;
  for (int v = 0; v < 640; ++v) {
    for (int u = 0; u < 640; ++u) {
      CHECK(f.mask(u, v) != 1);
      if (f.mask(u, v) == 2) {
        ++covered;
        CHECK(std::abs(f.depth(u, v) - 0.85f) < 1e-5f);
      }
    }
  }
  CHECK(covered > 0.9 * (0.14 * 600 / 0.85) * (0.14 * 600 / 0.85));
}

TEST_CASE("render -> depth_to_cloud recovers points on the true surfaces") {
  const Camera cam = Camera::top_down(1.0f);
  const Vec3 size(0.1f, 0.06f, 0.05f), centre(-0.1f, 0.05f, 0.1f);  // floating: only the top is seen
  const float radius = 0.05f;
  const Vec3 sphere_centre(0.1f, 0.0f, 0.05f);
  const RenderedFrame f =
      render(cam, {box_at(size, centre, 0.3f), translated(make_sphere(radius, 48, 24), sphere_centre)});
  const Cloud box_pts = depth_to_cloud(f.depth, cam, &f.mask, 1);
  REQUIRE(box_pts.cols() > 1000);
  const Pose inv = pose_from_xyz_yaw(centre, 0.3f).inverse(Eigen::Isometry);
  int top = 0;
  for (Eigen::Index i = 0; i < box_pts.cols(); ++i) {
    // On the box's surface: inside it, and on one of its faces (perspective shows a side too).
    const Vec3 q = (inv * Vec3(box_pts.col(i))).cwiseAbs() - 0.5f * size;
    REQUIRE(q.maxCoeff() < 1e-5f);
    REQUIRE(q.maxCoeff() > -1e-5f);
    if (std::abs(q.z()) < 1e-5f) ++top;
  }
  CHECK(top > box_pts.cols() / 2);
  // The sphere mesh is an inscribed polyhedron: points lie between its inner radius and radius.
  const Cloud sphere_pts = depth_to_cloud(f.depth, cam, &f.mask, 2);
  REQUIRE(sphere_pts.cols() > 1000);
  for (Eigen::Index i = 0; i < sphere_pts.cols(); ++i) {
    const float d = (Vec3(sphere_pts.col(i)) - sphere_centre).norm();
    REQUIRE(d <= radius + 1e-5f);
    REQUIRE(d >= radius * 0.99f);
  }
  const Cloud table = depth_to_cloud(f.depth, cam, &f.mask, 0);
  CHECK(table.row(2).cwiseAbs().maxCoeff() < 1e-5f);
}

TEST_CASE("render: table extent, background, no table") {
  const Camera cam = Camera::top_down(1.0f);
  RenderSettings s;
  s.table_half_extent = 0.3f;  // 0.3 m = 180 px from the centre at 1 m
  const RenderedFrame f = render(cam, {}, {}, s);
  CHECK(f.depth(320, 320) == Approx(1.0f));
  CHECK(f.depth(5, 320) == 0.0f);  // beyond the table: no return
  CHECK(f.color(5, 320).r == s.background.r);
  s.render_table = false;
  const RenderedFrame g = render(cam, {box_at(Vec3(0.1f, 0.1f, 0.1f), Vec3(0, 0, 0.05f))}, {Rgb{200, 10, 10}}, s);
  CHECK(g.depth(320, 320) == Approx(0.9f));
  CHECK(g.depth(320, 100) == 0.0f);
  // The top face (normal +z) is lit: shade = ambient + (1 - ambient) * l.z.
  const Vec3 l = s.light_dir.normalized();
  CHECK(g.color(320, 320).r == static_cast<int>(std::round(200 * (s.ambient + (1 - s.ambient) * l.z()))));
}

TEST_CASE("render_into reuses a frame and gives the same result as render") {
  const Camera cam = small_camera();
  const std::vector<TriangleMesh> a{box_at(Vec3(0.1f, 0.1f, 0.1f), Vec3(0, 0, 0.05f))};
  const std::vector<TriangleMesh> b{translated(make_sphere(0.05f), Vec3(0.1f, 0, 0.05f))};
  RenderedFrame frame;
  render_into(frame, cam, a);
  render_into(frame, cam, b);
  const RenderedFrame fresh = render(cam, b);
  CHECK(frame.depth.data == fresh.depth.data);
  CHECK(frame.mask.data == fresh.mask.data);
  render_into(frame, Camera::top_down(), b);  // another size
  CHECK(frame.depth.width == 640);
  CHECK(frame.depth.data == render(Camera::top_down(), b).depth.data);
}

TEST_CASE("render validates its input") {
  const Camera cam = Camera::top_down();
  const TriangleMesh box = make_box(Vec3(0.1f, 0.1f, 0.1f));
  CHECK_THROWS_WITH(render(cam, {box, box}, {Rgb{}}), Catch::Contains("colours"));
  TriangleMesh bad = box;
  bad.faces(0, 0) = 99;
  CHECK_THROWS_WITH(render(cam, {box, bad}), Catch::Contains("mesh 1"));
  RenderSettings s;
  s.near_plane = 0.0f;
  CHECK_THROWS_AS(render(cam, {box}, {}, s), Error);
  Camera broken = cam;
  broken.intrinsics.fx = -1.0f;
  CHECK_THROWS_AS(render(broken, {box}), Error);
}

TEST_CASE("add_depth_noise: seeded Gaussian on returns only") {
  DepthImage d(200, 200, 1.0f);
  d(0, 0) = 0.0f;
  DepthImage a = d, b = d;
  add_depth_noise(a, 0.002f, 42);
  add_depth_noise(b, 0.002f, 42);
  CHECK(a.data == b.data);
  CHECK(a(0, 0) == 0.0f);
  double sum = 0.0, sq = 0.0;
  for (std::size_t i = 1; i < a.data.size(); ++i) {
    sum += a.data[i] - 1.0;
    sq += (a.data[i] - 1.0) * (a.data[i] - 1.0);
  }
  const double n = static_cast<double>(a.data.size() - 1);
  CHECK(std::abs(sum / n) < 3e-5);
  CHECK(std::sqrt(sq / n) == Approx(0.002).epsilon(0.02));
  add_depth_noise(b, 0.002f, 43);
  CHECK(a.data != b.data);
  CHECK_THROWS_AS(add_depth_noise(a, -1.0f, 1), Error);
}

TEST_CASE("instance_color: distinct neighbouring colours") {
  for (std::size_t k = 0; k < 30; ++k) {
    const Rgb a = instance_color(k), b = instance_color(k + 1);
    CHECK(std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b) > 40);
  }
}
