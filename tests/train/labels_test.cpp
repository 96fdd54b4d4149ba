#include <catch2/catch.hpp>

#include "../geometry/test_meshes.hpp"
#include "clutterest/train/labels.hpp"

using namespace clutterest;

namespace {
// Unsigned distance to the surface of the box [lo, hi].
float box_surface_distance(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  const Vec3 q = p.cwiseMax(lo).cwiseMin(hi);
  if ((q - p).norm() > 0) return (q - p).norm();
  return std::min((p - lo).minCoeff(), (hi - p).minCoeff());
}
}  // namespace

TEST_CASE("shape labels on a box are exactly the analytic surface test") {
  const Vec3 lo(-0.4f, -0.2f, -0.3f), hi(0.4f, 0.2f, 0.3f);
  const TriangleMesh box = test::box_mesh(lo, hi);
  ShapeQuerySettings s;
  s.uniform = 2000;
  s.near_surface = 2000;
  s.on_surface = 300;
  s.near_guide = 500;
  s.volume_min = Vec3::Constant(-0.5f);
  s.volume_max = Vec3::Constant(0.5f);
  const Cloud guides = test::box_mesh(Vec3(-0.1f, -0.1f, -0.1f), Vec3(0.1f, 0.1f, 0.1f)).vertices;
  const LabeledQueries q = shape_queries(box, guides, s, 42);
  REQUIRE(q.points.cols() == s.total(true));
  int positives = 0, negatives = 0;
  for (Eigen::Index i = 0; i < q.points.cols(); ++i) {
    const float d = box_surface_distance(q.points.col(i), lo, hi);
    if (std::abs(d - s.surface_threshold) < 1e-6f) continue;  // float ties at the threshold
    REQUIRE(q.labels[i] == (d <= s.surface_threshold ? 1.0f : 0.0f));
    REQUIRE((q.points.col(i).array() >= s.volume_min.array()).all());
    REQUIRE((q.points.col(i).array() <= s.volume_max.array()).all());
    (q.labels[i] > 0 ? positives : negatives)++;
  }
  // On-surface queries are all positive; near-surface ones give both classes.
  for (int i = s.uniform + s.near_surface; i < s.uniform + s.near_surface + s.on_surface; ++i)
    REQUIRE(q.labels[i] == 1.0f);
  CHECK(positives > s.on_surface);
  CHECK(negatives > s.uniform / 2);
}

TEST_CASE("shape labels on a sphere mesh match the brute-force mesh distance") {
  const TriangleMesh sphere = test::sphere_mesh(Vec3(0.0f, 0.0f, 0.0f), 0.3f, 10, 20);
  ShapeQuerySettings s;
  s.uniform = 500;
  s.near_surface = 500;
  s.on_surface = 100;
  const LabeledQueries q = shape_queries(sphere, Cloud(3, 0), s, 7);
  REQUIRE(q.points.cols() == s.total(false));
  for (Eigen::Index i = 0; i < q.points.cols(); ++i) {
    const float d = point_mesh_distance_brute_force(sphere, q.points.col(i));
    if (std::abs(d - s.surface_threshold) < 1e-6f) continue;
    REQUIRE(q.labels[i] == (d <= s.surface_threshold ? 1.0f : 0.0f));
  }
}

TEST_CASE("shape queries are deterministic per seed") {
  const TriangleMesh box = test::box_mesh(Vec3(-0.3f, -0.3f, -0.3f), Vec3(0.3f, 0.3f, 0.3f));
  const ShapeQuerySettings s;
  const LabeledQueries a = shape_queries(box, Cloud(3, 0), s, 9), b = shape_queries(box, Cloud(3, 0), s, 9);
  const LabeledQueries c = shape_queries(box, Cloud(3, 0), s, 10);
  CHECK(a.points == b.points);
  CHECK(a.labels == b.labels);
  CHECK(a.points != c.points);
}

TEST_CASE("scaled IoU is the exact IoU of scaled boxes") {
  CHECK(scaled_iou(Vec3(1, 2, 3), Vec3(1, 2, 3)) == Approx(1.0));
  CHECK(scaled_iou(Vec3(1, 1, 1), Vec3(2, 1, 1)) == Approx(0.5));
  CHECK(scaled_iou(Vec3(1, 1, 1), Vec3(2, 0.5f, 1)) == Approx(0.5 / (1 + 1 - 0.5)));
  // Brute-force voxel count of two centred boxes.
  const Vec3 a(0.8f, 0.5f, 0.3f), b(0.6f, 0.7f, 0.3f);
  long inter = 0, uni = 0;
  const int n = 80;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 p = (Vec3(float(i), float(j), float(k)) + Vec3::Constant(0.5f)) / float(n) - Vec3::Constant(0.5f);
        const bool ia = (p.cwiseAbs().array() <= 0.5f * a.array()).all();
        const bool ib = (p.cwiseAbs().array() <= 0.5f * b.array()).all();
        inter += ia && ib;
        uni += ia || ib;
      }
  CHECK(scaled_iou(a, b) == Approx(double(inter) / double(uni)).epsilon(0.03));
  CHECK_THROWS_AS(scaled_iou(Vec3(0, 1, 1), Vec3(1, 1, 1)), Error);
}

TEST_CASE("scale labels follow Eq. (2)") {
  const Vec3 truth(0.6f, 0.4f, 0.3f);
  ScaleQuerySettings s;
  const LabeledQueries q = scale_queries(truth, s, 3);
  REQUIRE(q.points.cols() == s.near + s.wide);
  int pos = 0;
  for (Eigen::Index i = 0; i < q.points.cols(); ++i) {
    REQUIRE(q.labels[i] == (scaled_iou(q.points.col(i), truth) >= 0.75f ? 1.0f : 0.0f));
    pos += q.labels[i] > 0;
  }
  CHECK(pos > 10);
  CHECK(pos < q.points.cols() - 10);
}

TEST_CASE(
    "shape labels with a label scale measure the distance on the scaled mesh (the metres "
    "reading)") {
  const Vec3 lo(-0.4f, -0.2f, -0.3f), hi(0.4f, 0.2f, 0.3f);
  const TriangleMesh box = test::box_mesh(lo, hi);
  ShapeQuerySettings s;
  s.uniform = 1500;
  s.near_surface = 1500;
  s.on_surface = 200;
  s.near_sigma = 0.05f;
  s.volume_min = Vec3::Constant(-0.5f);
  s.volume_max = Vec3::Constant(0.5f);
  s.label_scale = Vec3(0.1f, 0.2f, 0.05f);  // anisotropic: a box of 8 x 8 x 3 cm
  s.surface_threshold = 0.002f;             // 2 mm on the scaled box
  const LabeledQueries q = shape_queries(box, Cloud(3, 0), s, 5);
  const Vec3 slo = s.label_scale.cwiseProduct(lo), shi = s.label_scale.cwiseProduct(hi);
  int positives = 0, disagree = 0;
  for (Eigen::Index i = 0; i < q.points.cols(); ++i) {
    const Vec3 p = q.points.col(i);
    const float d = box_surface_distance(s.label_scale.cwiseProduct(p), slo, shi);
    if (std::abs(d - s.surface_threshold) < 1e-6f) continue;
    REQUIRE(q.labels[i] == (d <= s.surface_threshold ? 1.0f : 0.0f));
    positives += q.labels[i] > 0;
    // The unscaled rule would label differently somewhere: the scale is not a no-op.
    disagree += (box_surface_distance(p, lo, hi) <= s.surface_threshold) != (q.labels[i] > 0);
  }
  CHECK(positives > s.on_surface);
  CHECK(disagree > 100);
  ShapeQuerySettings bad = s;
  bad.label_scale = Vec3(1.0f, 0.0f, 1.0f);
  CHECK_THROWS_WITH(shape_queries(box, Cloud(3, 0), bad, 5), Catch::Contains("label_scale must be positive"));
}
