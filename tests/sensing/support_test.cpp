#include "clutterest/sensing/support.hpp"

#include <catch2/catch.hpp>

#include "clutterest/core/error.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/objects/primitives.hpp"
#include "clutterest/sensing/rasterizer.hpp"

using namespace clutterest;

namespace {
// Boxes (size, centre) seen by the default top-down camera: mask id k + 1 is box k.
Observation view(const std::vector<std::pair<Vec3, Vec3>>& boxes) {
  std::vector<TriangleMesh> meshes;
  for (const auto& [size, centre] : boxes)
    meshes.push_back(transformed(make_box(size), pose_from_xyz_yaw(centre, 0.0f)));
  Observation obs;
  obs.camera = Camera::top_down();
  const RenderedFrame f = render(obs.camera, meshes);
  obs.depth = f.depth;
  obs.mask = f.mask;
  return obs;
}
}  // namespace

TEST_CASE("support: a box on the table rests on the table", "[support]") {
  const Observation obs = view({{Vec3(0.08f, 0.06f, 0.05f), Vec3(0.0f, 0.0f, 0.025f)}});
  const SupportEstimate s = support_height(obs, 1);
  CHECK_FALSE(s.on_object);
  CHECK(s.z == 0.0f);
  CHECK(s.ring_points > 100);
  CHECK(s.candidates == s.ring_points);  // the table is all around, 5 cm below the top
}

TEST_CASE("support: a box resting on a larger box rests on that box's top", "[support]") {
  // A 20 x 20 x 10 cm box on the table, an 8 x 6 x 5 cm box on it (its bottom at 10 cm).
  const Observation obs = view(
      {{Vec3(0.20f, 0.20f, 0.10f), Vec3(0.0f, 0.0f, 0.05f)}, {Vec3(0.08f, 0.06f, 0.05f), Vec3(0.02f, -0.01f, 0.125f)}});
  const SupportEstimate top = support_height(obs, 2);
  CHECK(top.on_object);
  CHECK(top.z == Approx(0.10f).margin(0.002f));
  const SupportEstimate bottom = support_height(obs, 1);  // the big box itself: on the table
  CHECK_FALSE(bottom.on_object);
  CHECK(bottom.z == 0.0f);
}

TEST_CASE("support: a lower neighbour beside a box is not its support", "[support]") {
  // A tall box with a low one against a quarter of its outline: the table dominates the ring.
  const Observation obs = view(
      {{Vec3(0.06f, 0.06f, 0.15f), Vec3(0.0f, 0.0f, 0.075f)}, {Vec3(0.03f, 0.06f, 0.03f), Vec3(0.046f, 0.0f, 0.015f)}});
  const SupportEstimate s = support_height(obs, 1);
  CHECK(s.candidates > 100);
  CHECK_FALSE(s.on_object);
  // Asking for a small coverage lets the neighbour's top through: the rule is the quantile.
  SupportSettings lax;
  lax.coverage = 0.1f;
  const SupportEstimate l = support_height(obs, 1, lax);
  CHECK(l.on_object);
  CHECK(l.z == Approx(0.03f).margin(0.002f));
}

TEST_CASE("support: too few candidates, an unseen id and bad settings", "[support]") {
  const Observation obs = view(
      {{Vec3(0.20f, 0.20f, 0.10f), Vec3(0.0f, 0.0f, 0.05f)}, {Vec3(0.08f, 0.06f, 0.05f), Vec3(0.02f, -0.01f, 0.125f)}});
  SupportSettings few;
  few.min_points = 1000000;
  CHECK_FALSE(support_height(obs, 2, few).on_object);
  const SupportEstimate none = support_height(obs, 7);
  CHECK_FALSE(none.on_object);
  CHECK(none.ring_points == 0);
  SupportSettings bad;
  bad.ring = 0;
  CHECK_THROWS_WITH(support_height(obs, 2, bad), Catch::Contains("ring"));
  bad = {};
  bad.coverage = 0.0f;
  CHECK_THROWS_WITH(support_height(obs, 2, bad), Catch::Contains("coverage"));
  CHECK_THROWS_WITH(support_height(obs, 0), Catch::Contains("instance"));
  Observation small = obs;
  small.mask = InstanceMask(10, 10, 0);
  CHECK_THROWS_WITH(support_height(small, 1), Catch::Contains("sizes differ"));
}

TEST_CASE("support: rest_on_support lifts exactly the points below", "[support]") {
  Cloud p(3, 4);
  p << 0, 1, 2, 3,  //
      0, 0, 0, 0,   //
      0.0f, 0.05f, 0.1f, 0.2f;
  CHECK(rest_on_support(p, 0.1f) == 2);
  CHECK(p(2, 0) == 0.1f);
  CHECK(p(2, 1) == 0.1f);
  CHECK(p(2, 2) == 0.1f);
  CHECK(p(2, 3) == 0.2f);
  CHECK(p.row(0).sum() == 6.0f);  // x and y untouched
  CHECK_THROWS_WITH(rest_on_support(p, std::nanf("")), Catch::Contains("finite"));
}
