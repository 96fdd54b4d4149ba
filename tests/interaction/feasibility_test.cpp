#include "clutterest/interaction/feasibility.hpp"

#include <catch2/catch.hpp>

#include "test_scene.hpp"

using namespace clutterest;
using test_scene::Scene;
using test_scene::square;

static_assert(PushChecker<WorkspaceClip>);
static_assert(PushChecker<HeightMapClearance>);

namespace {
Push push_at(Vec2 s, Vec2 d, float dist = 0.15f) {
  Push p;
  p.start = Vec3(s.x(), s.y(), 0.02f);
  p.direction = Vec3(d.x(), d.y(), 0.0f).normalized();
  p.distance = dist;
  return p;
}
}  // namespace

TEST_CASE("workspace clip: inside unchanged, end clipped, start outside rejected", "[feasibility]") {
  Scene s;
  s.estimates.push_back(square(250, 250, 10, [](int, int) { return 0.5f; }));
  s.build();
  WorkspaceClip c;
  const Push in = push_at({0.0f, 0.0f}, {1.0f, 0.0f});
  auto r = c.check(in, s.context());
  CHECK(r.feasible);
  CHECK_FALSE(r.clipped);
  CHECK(r.push.distance == in.distance);
  r = c.check(push_at({0.4f, 0.0f}, {1.0f, 0.0f}), s.context());
  CHECK(r.feasible);
  CHECK(r.clipped);
  CHECK(r.push.distance == Approx(0.1f).margin(1e-5));
  r = c.check(push_at({0.49f, 0.3f}, {1.0f, 1.0f}), s.context());
  CHECK_FALSE(r.feasible);  // only ~1 cm left
  CHECK_THAT(r.reason, Catch::Contains("leave the workspace"));
  r = c.check(push_at({0.6f, 0.0f}, {-1.0f, 0.0f}), s.context());
  CHECK_FALSE(r.feasible);
  CHECK_THAT(r.reason, Catch::Contains("outside"));
  c.settings.margin = 0.05f;
  r = c.check(push_at({0.3f, -0.43f}, {0.0f, -1.0f}), s.context());
  CHECK_FALSE(r.feasible);
}

TEST_CASE("height-map clearance: a descent onto an object is shifted back, a clear one passes", "[feasibility]") {
  // A 5 cm tall 2 cm square at pixels u 250-259, v 250-259: x in [0, 0.02), y in (-0.02, 0].
  Scene s;
  s.estimates.push_back(square(
      250, 250, 10, [](int, int) { return 0.5f; }, 0.05f));
  s.build();
  HeightMapClearance c;  // radius 1 cm + 5 mm margin, 2 mm steps
  // Clear: 10 cm to the left of the object, pushing +x.
  const Push clear = push_at({-0.1f, -0.01f}, {1.0f, 0.0f});
  auto r = c.check(clear, s.context());
  REQUIRE(r.feasible);
  CHECK(r.shifted == 0.0f);
  CHECK(r.push.start == clear.start);
  CHECK(r.push.direction == clear.direction);
  CHECK(r.push.distance == clear.distance);
  CHECK(r.reason.empty());
  // Onto the object, pushing +x: moved back until 1.5 cm left of its left edge (x = 0).
  const Push onto = push_at({0.011f, -0.011f}, {1.0f, 0.0f});
  CHECK_FALSE(c.descent_clear(s.heights, onto.start.x(), onto.start.y(), 0.01f));
  r = c.check(onto, s.context());
  REQUIRE(r.feasible);
  CHECK(r.shifted > 0.0f);
  CHECK(r.push.start.x() < -0.015f + 1e-4f);
  CHECK(r.push.start.x() > -0.015f - 0.002f - 1e-4f);  // the first clear step
  CHECK(r.push.start.y() == Approx(onto.start.y()));
  CHECK(r.push.start.z() == Approx(0.02f));
  CHECK(r.shifted == Approx(onto.start.x() - r.push.start.x()).margin(1e-5));
  CHECK_THAT(r.reason, Catch::Contains("moved back"));
  // Diagonal push: the shift is along the direction.
  r = c.check(push_at({0.01f, -0.01f}, {1.0f, -1.0f}), s.context());
  REQUIRE(r.feasible);
  const Vec3 moved = r.push.start - Vec3(0.01f, -0.01f, 0.02f);
  CHECK(moved.normalized().isApprox(-r.push.direction, 1e-4f));
  // A low object (1 cm) does not block a push whose fingertip bottom is at 1 cm.
  Scene low;
  low.estimates.push_back(square(
      250, 250, 10, [](int, int) { return 0.5f; }, 0.009f));
  low.build();
  CHECK(c.check(onto, low.context()).shifted == 0.0f);
  // No room to shift: rejected.
  c.settings.max_shift = 0.01f;
  r = c.check(onto, s.context());
  CHECK_FALSE(r.feasible);
  CHECK_THAT(r.reason, Catch::Contains("descent blocked"));
  // Fingertip into the table.
  Push deep = clear;
  deep.start.z() = 0.005f;
  CHECK_FALSE(c.check(deep, s.context()).feasible);
  // Unobserved pixels are obstacles by default.
  Scene hole = s;
  int u = 0, v = 0;
  REQUIRE(hole.heights.grid.pixel(-0.1f, -0.01f, u, v));
  hole.heights.height(u, v) = std::nanf("");
  HeightMapClearance d;
  CHECK(d.check(clear, hole.context()).shifted > 0.0f);
  d.settings.unknown_is_obstacle = false;
  CHECK(d.check(clear, hole.context()).shifted == 0.0f);
}
