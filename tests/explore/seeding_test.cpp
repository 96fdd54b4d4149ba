// The explorer seeds each tracked object, not each step: an object whose view did not change gets
// exactly the same estimate, so "better" (Eq. (10)) never counts sampling noise.
#include "clutterest/explore/explorer.hpp"

#include <catch2/catch.hpp>

#include <vector>

#include "clutterest/estimate/prism_guided.hpp"
#include "clutterest/explore/scripted_world.hpp"
#include "clutterest/interaction/feasibility.hpp"

using namespace clutterest;

namespace {

// Pushes an empty corner of the table: nothing moves.
struct EmptyCornerPush {
  std::vector<Push> candidates(const PushContext&) const {
    Push p;
    p.start = Vec3(0.40f, -0.40f, 0.02f);
    p.direction = Vec3::UnitY();
    p.distance = 0.05f;
    return {p};
  }
};

using SeedExplorer =
    InteractiveExplorer<PrismShapeEstimator, PrismScaleEstimator, RadialExpFusion, EmptyCornerPush, WorkspaceClip>;

}  // namespace

TEST_CASE("explorer: an unchanged view keeps exactly its estimate (seeded per track)", "[explorer][seed]") {
  ScriptedWorld world({ScriptedObject::box(Vec2(0.0f, 0.0f), Vec3(0.06f, 0.04f, 0.05f), 0.3f),
                       ScriptedObject::cylinder(Vec2(-0.12f, 0.05f), 0.05f, 0.07f)});
  SeedExplorer ex;
  ex.shape = make_prism_shape_estimator();
  ex.settings.seed = 11;
  ex.settings.budget.threshold = 0.0f;
  ex.settings.budget.total = 2;
  ex.settings.budget.per_object = 2;
  const ExplorationResult r = ex.run(world);
  REQUIRE(r.steps.size() == 3);
  for (std::size_t s = 1; s < r.steps.size(); ++s) {
    REQUIRE(r.steps[s].estimates.size() == r.steps[0].estimates.size());
    CHECK(r.steps[s].tracks == r.steps[0].tracks);
    for (std::size_t i = 0; i < r.steps[0].estimates.size(); ++i) {
      CHECK(r.steps[s].estimates[i].shape.points == r.steps[0].estimates[i].shape.points);
      CHECK(r.steps[s].estimates[i].scale.factors == r.steps[0].estimates[i].scale.factors);
      CHECK(r.steps[s].object_uncertainty[i] == r.steps[0].object_uncertainty[i]);
    }
  }
  // The single-view API still seeds by step: another step, other proposals.
  const Observation obs = world.observe();
  const auto a = ex.estimate(obs, 0), b = ex.estimate(obs, 1);
  REQUIRE(a.size() == b.size());
  CHECK(a[0].shape.points != b[0].shape.points);
}
