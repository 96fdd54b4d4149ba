// The UR5's reach as a push check (Ur5ReachCheck): it refuses exactly the pushes the simulated
// arm refuses as unreachable, before anything moves.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "clutterest/uncertainty/map.hpp"
#include "clutterest_bullet/bullet_world.hpp"
#include "clutterest_bullet/ur5_reach.hpp"

using namespace clutterest;
using namespace clutterest::bullet;

namespace {

// An empty scene's context: no estimates, an unobserved height map.
struct EmptyContext {
  std::vector<ObjectEstimate> estimates;
  HeightMap heights;
  UncertaintyMap uncertainty;
  std::vector<int> counts;
  PushContext context() const { return PushContext{estimates, heights, uncertainty, counts, 0, PushBudget{}, 0}; }
};

Push push_at(float x, float y, const Vec3& dir) {
  Push p;
  p.start = Vec3(x, y, 0.02f);
  p.direction = dir;
  p.distance = 0.15f;
  return p;
}

}  // namespace

TEST_CASE("UR5 reach: the check refuses exactly what the simulated arm cannot reach", "[bullet][ur5][reach]") {
  BulletWorld world;
  const Ur5ReachCheck reach = world.reach_check();
  REQUIRE(reach.reach);
  CHECK(reach.from == world.home_joints());
  const EmptyContext empty;
  const PushContext ctx = empty.context();
  CHECK(reach.travel_height(ctx) == Approx(world.settings().arm.approach_height));
  // A grid over the drop regions and beyond, both ways along x and along y.
  std::vector<Push> refused, accepted;
  for (int i = 0; i <= 12; ++i) {
    for (int j = 0; j <= 12; ++j) {
      const float x = -0.45f + 0.075f * i, y = -0.45f + 0.075f * j;
      for (const Vec3& d : {Vec3(1.0f, 0.0f, 0.0f), Vec3(-1.0f, 0.0f, 0.0f), Vec3(0.0f, 1.0f, 0.0f)}) {
        const Push p = push_at(x, y, d);
        const FeasibilityResult r = reach.check(p, ctx);
        CHECK(r.push.start == p.start);  // never moves a push
        if (r.feasible) {
          accepted.push_back(p);
        } else {
          CHECK_THAT(r.reason, Catch::StartsWith("out of the arm's reach: "));
          refused.push_back(p);
        }
      }
    }
  }
  // Some of both: the disk under the base (x = -0.38) and the far corners are out of reach.
  REQUIRE(refused.size() >= 5);
  INFO(refused.size() << " refused, " << accepted.size() << " accepted");
  REQUIRE(accepted.size() > 2 * refused.size());
  CHECK_FALSE(reach.check(push_at(-0.38f, 0.0f, Vec3::UnitY()), ctx).feasible);
  // The world agrees on every refused push (nothing moves: these end at the plan)...
  for (const Push& p : refused) {
    const PushOutcome out = world.execute(p);
    CHECK(out.status == PushStatus::unreachable);
    CHECK_THAT(out.message, Catch::Contains(reach.reach->plan_push(p, reach.travel_height(ctx), reach.from).message));
  }
  CHECK(world.pushes_executed() == 0);
  // ...and executes accepted ones (an empty table: nothing blocks the descent).
  for (const std::size_t k : {std::size_t{0}, accepted.size() / 2}) {
    const PushOutcome out = world.execute(accepted[k]);
    CHECK(out.status == PushStatus::executed);
    CHECK(out.message.empty());
  }
}

TEST_CASE("UR5 reach: the travel height follows the heap, no reach passes every push", "[bullet][ur5][reach]") {
  BulletWorld world;
  const Ur5ReachCheck reach = world.reach_check();
  EmptyContext scene;
  scene.heights.height = Image<float>(4, 4, std::numeric_limits<float>::quiet_NaN());
  scene.heights.height(1, 2) = 0.31f;
  const double clearance = world.settings().arm.approach_clearance;
  CHECK(reach.travel_height(scene.context()) == Approx(0.31 + clearance));
  scene.heights.height(1, 2) = 0.02f;
  CHECK(reach.travel_height(scene.context()) == Approx(world.settings().arm.approach_height));

  const Push under_base = push_at(-0.38f, 0.0f, Vec3::UnitY());
  const Ur5ReachCheck none;
  CHECK(none.check(under_base, scene.context()).feasible);
  CHECK_FALSE(reach.check(under_base, scene.context()).feasible);
  Push bad = under_base;
  bad.distance = -1.0f;
  CHECK_THROWS_AS(reach.check(bad, scene.context()), Error);
  CHECK_THROWS_AS(reach.reach->plan_push(under_base, std::nan(""), reach.from), Error);
}
