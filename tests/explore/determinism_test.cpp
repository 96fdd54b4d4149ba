// Same seed, same result: the explorer with learned estimators gives bit-identical estimates and
// push decisions with 1 and with 2 threads, and differs for another seed.
#include <catch2/catch.hpp>

#include "../../fuzz/fuzz_targets_core.hpp"
#include "clutterest/explore/explorer.hpp"
#include "clutterest/explore/scripted_world.hpp"
#include "clutterest/interaction/uncertainty_guided.hpp"

namespace determinism_test {  // its own: a unity batch holds other files with helpers of the same names
using namespace clutterest;

namespace {
using Explorer = InteractiveExplorer<ShapeEstimator<>, ScaleEstimator<>, RadialExpFusion, UncertaintyGuidedPush>;

ExplorationResult explore(int threads, std::uint64_t seed) {
  ScriptedWorld world({ScriptedObject::box({-0.06f, 0.0f}, {0.05f, 0.04f, 0.05f}),
                       ScriptedObject::box({0.05f, 0.01f}, {0.04f, 0.06f, 0.04f}, 0.4f),
                       ScriptedObject::cylinder({0.0f, 0.09f}, 0.04f, 0.07f)});
  Explorer e;
  e.shape = ShapeEstimator<>(HyperSource(fuzz::fuzz_network(3)));
  e.scale = ScaleEstimator<>(HyperSource(fuzz::fuzz_network(3)));
  e.shape.refiner.settings.proposals = 256;
  e.shape.refiner.settings.iterations = 5;
  e.scale.refiner.settings.proposals = 64;
  e.scale.refiner.settings.iterations = 5;
  e.settings.threads = threads;
  e.settings.seed = seed;
  e.settings.keep_maps = false;
  e.settings.budget.total = 3;
  e.settings.budget.threshold = 0.0f;  // never certain enough: the budget stops the loop
  return e.run(world);
}
}  // namespace

TEST_CASE("explorer: bit-identical estimates and pushes with 1 and 2 threads", "[explorer][determinism]") {
  const ExplorationResult a = explore(1, 42);
  const ExplorationResult b = explore(2, 42);
  REQUIRE(a.steps.size() == b.steps.size());
  REQUIRE(a.steps.size() >= 2);
  for (std::size_t s = 0; s < a.steps.size(); ++s) {
    const auto& x = a.steps[s];
    const auto& y = b.steps[s];
    REQUIRE(x.estimates.size() == y.estimates.size());
    REQUIRE(x.estimates.size() == 3);
    for (std::size_t i = 0; i < x.estimates.size(); ++i) {
      CHECK(x.estimates[i].scale.factors == y.estimates[i].scale.factors);
      CHECK(x.estimates[i].scale.uncertainty == y.estimates[i].scale.uncertainty);
      CHECK(x.estimates[i].shape.points == y.estimates[i].shape.points);
      CHECK(x.estimates[i].shape.uncertainty == y.estimates[i].shape.uncertainty);
      CHECK(x.estimates[i].fused == y.estimates[i].fused);
    }
    REQUIRE(x.push.has_value() == y.push.has_value());
    if (x.push) {
      CHECK(x.push->start == y.push->start);
      CHECK(x.push->direction == y.push->direction);
      CHECK(x.push->object == y.push->object);
    }
  }
  CHECK(a.pushes == b.pushes);
  // A different seed draws other proposals: the estimates change.
  const ExplorationResult c = explore(1, 43);
  const Cloud& pc = c.steps[0].estimates[0].shape.points;
  const Cloud& pa = a.steps[0].estimates[0].shape.points;
  CHECK_FALSE((pc.cols() == pa.cols() && pc == pa));  // Eigen's == needs equal sizes
}

}  // namespace determinism_test
