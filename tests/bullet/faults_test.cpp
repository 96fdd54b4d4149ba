// Simulation faults in the Bullet world (issue: reliability): a scene that does not settle, a push
// asked below the table, a frame in which an object is invisible, a push that fails IK inside the
// loop. Each is recorded as an outcome; the loop keeps going and its records stay consistent.
// (An object pushed off the table: ur5_arm_test.cpp.)

#include "clutterest/estimate/prism_guided.hpp"

#include "clutterest_bullet/bullet_world.hpp"

#include <catch2/catch.hpp>

#include "fixtures.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "clutterest/explore/explorer.hpp"
#include "clutterest/interaction/feasibility.hpp"
#include "clutterest/interaction/uncertainty_guided.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest/objects/primitives.hpp"
#include "clutterest/uncertainty/fusion.hpp"

using namespace clutterest;
using namespace clutterest::bullet;

namespace {

using clutterest_test::box_model;

/// The classical estimators (no model file needed), the paper's strategy, a permissive check.
using Explorer = InteractiveExplorer<PrismShapeEstimator, PrismScaleEstimator, RadialExpFusion, UncertaintyGuidedPush,
                                     WorkspaceClip>;

Explorer make_explorer(int pushes) {
  Explorer ex;
  ex.shape = make_prism_shape_estimator();
  ex.settings.budget.threshold = 0.0f;  // never certain: only the budget ends the run
  ex.settings.budget.total = pushes;
  ex.settings.threads = 1;
  ex.settings.seed = 5;
  return ex;
}

int mask_pixels(const Observation& obs, int id) {
  return static_cast<int>(std::count(obs.mask.data.begin(), obs.mask.data.end(), static_cast<std::uint16_t>(id)));
}

}  // namespace

TEST_CASE("faults: a scene that does not settle is flagged, and the loop still runs on it", "[bullet][faults]") {
  BulletWorld world;
  ClutterSettings c = ClutterSettings::easy();
  c.max_steps_per_drop = 1;  // no time to come to rest
  c.max_final_steps = 1;
  const SceneReport r = world.generate(ycb_catalogue(), c, 11);
  CHECK_FALSE(r.settled);
  CHECK(r.drops_unsettled > 0);
  CHECK_FALSE(r.message.empty());
  CHECK(world.num_objects() == 10);

  const ExplorationResult res = make_explorer(1).run(world);
  REQUIRE(res.steps.size() == 2);  // one push, then the final observation
  REQUIRE(res.steps[0].push.has_value());
  REQUIRE(res.steps[0].outcome.has_value());  // whatever it was, it is recorded
  CHECK_FALSE(res.steps[0].estimates.empty());
  CHECK(res.stop == StopReason::total_budget);
  CHECK(res.pushes == 1);
}

TEST_CASE("faults: a push asked below the table is executed at the lowest push height", "[bullet][faults]") {
  BulletWorld world;
  world.add_object(box_model(Vec3(0.05f, 0.05f, 0.05f), 0.2f), Pose(Eigen::Translation3f(0.1f, 0.0f, 0.025f)));
  world.settle(480);
  Push p;
  p.start = Vec3(0.0f, 0.0f, -0.05f);  // 5 cm into the table
  p.direction = Vec3::UnitX();
  p.distance = 0.15f;
  const PushOutcome out = world.execute(p);
  INFO(out.message);
  REQUIRE(out.status == PushStatus::executed);
  const PushRecord& rec = world.last_push();
  CHECK(rec.start.z() == Approx(world.settings().arm.min_push_height).margin(1e-4));
  float lowest = 1.0f;
  for (const Vec3& tip : rec.tip_trajectory) lowest = std::min(lowest, tip.z());
  REQUIRE_FALSE(rec.tip_trajectory.empty());
  CHECK(lowest > 0.0f);  // the tool tip never went into the table
  // The box was pushed, and the table is still where it was: the box rests on it.
  const Pose after = world.pose(0);
  CHECK(after.translation().x() > 0.12f);
  CHECK(after.translation().z() == Approx(0.025f).margin(0.003f));
}

TEST_CASE("faults: an object hidden in one frame is not estimated there, the loop goes on", "[bullet][faults]") {
  BulletWorld world;
  // A small box on the table with a wide flat board resting on top of it: from above, only the
  // board is visible.
  const int hidden =
      world.add_object(box_model(Vec3(0.04f, 0.04f, 0.03f), 0.1f), Pose(Eigen::Translation3f(0.0f, 0.05f, 0.015f)));
  const int board =
      world.add_object(box_model(Vec3(0.16f, 0.16f, 0.01f), 0.05f), Pose(Eigen::Translation3f(0.0f, 0.05f, 0.036f)));
  world.settle(480);
  const Observation first = world.observe();
  REQUIRE(mask_pixels(first, board + 1) > 0);
  REQUIRE(mask_pixels(first, hidden + 1) == 0);

  const ExplorationResult res = make_explorer(2).run(world);
  REQUIRE(res.steps.size() == 3);
  // Step 0 estimates the visible object only, named by its mask id.
  REQUIRE(res.steps[0].estimates.size() == 1);
  CHECK(res.steps[0].estimates[0].instance == board + 1);
  CHECK(res.steps[0].object_uncertainty.size() == 1);
  CHECK(res.steps[0].tracks.size() == 1);
  // Every step's records are per estimate, and every push carries an outcome.
  for (const ExplorationStep& s : res.steps) {
    CHECK(s.object_uncertainty.size() == s.estimates.size());
    CHECK(s.tracks.size() == s.estimates.size());
    CHECK(s.push_counts.size() == s.estimates.size());
    for (const ObjectEstimate& e : s.estimates) {
      CHECK(e.instance >= 1);
      CHECK(e.instance <= world.num_objects());
    }
    if (s.push) CHECK(s.outcome.has_value());
  }
  CHECK(world.num_objects() == 2);  // nothing dropped from the world's records
}

TEST_CASE("faults: an unreachable push inside the loop is an outcome, the next step goes on", "[bullet][faults]") {
  BulletWorld world;
  // One box right under the arm's base, where the wrist cannot reach (the dead zone).
  const Vec3 base = world.settings().arm.base.translation().cast<float>();
  world.add_object(box_model(Vec3(0.06f, 0.06f, 0.06f), 0.2f), Pose(Eigen::Translation3f(base.x(), base.y(), 0.03f)));
  world.settle(480);
  const ExplorationResult res = make_explorer(2).run(world);
  // The loop goes on after the failed push (step 1 is observed and estimated); the guided push's
  // only candidate is that failed push, which is never tried twice, so the run ends there.
  REQUIRE(res.steps.size() == 2);
  CHECK(res.steps[1].estimates.size() == 1);
  CHECK_FALSE(res.steps[1].push.has_value());
  int unreachable = 0;
  for (const ExplorationStep& s : res.steps) {
    if (!s.outcome) continue;
    CHECK_FALSE(s.outcome->message.empty());
    unreachable += s.outcome->status == PushStatus::unreachable;
  }
  CHECK(unreachable >= 1);
  CHECK(res.executed + unreachable <= res.pushes);
  CHECK(world.pushes_executed() == res.executed);
}
