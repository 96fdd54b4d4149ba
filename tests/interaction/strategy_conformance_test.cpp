// The InteractionStrategy contract, for every strategy: valid pushes (unit, horizontal, positive
// length) that start and end in the workspace, at the configured length and height, on objects
// with budget left; nothing when every per-object budget is spent; the same list for the same
// context and seed. And, for the strategies that target uncertain objects only, nothing when
// every object is below the threshold.

#include <catch2/catch.hpp>

#include "clutterest/interaction/exposure_push.hpp"
#include "clutterest/interaction/memory_strategy.hpp"
#include "clutterest/interaction/random_push.hpp"
#include "clutterest/interaction/uncertainty_guided.hpp"
#include "test_scene.hpp"

using namespace clutterest;

namespace strategy_conformance {
// Three objects near the table centre with a gradient of uncertainty across each; the odd
// pixel columns of every footprint unseen (what the memory-guided and exposure pushes look for).
test_scene::Scene scene() {
  test_scene::Scene s;
  s.estimates.push_back(test_scene::square(220, 230, 12, [](int i, int j) { return 0.3f + 0.03f * i + 0.01f * j; }));
  s.estimates.push_back(test_scene::rect(240, 230, 16, 10, [](int i, int) { return 0.6f - 0.02f * i; }));
  s.estimates.push_back(test_scene::square(230, 260, 14, [](int, int j) { return 0.25f + 0.02f * j; }));
  s.build();
  for (ObjectFootprint& fp : s.uncertainty.objects)
    for (std::size_t j = 0; j < fp.pixels.size(); ++j) fp.seen[j] = (fp.pixels[j] % 2 == 0) ? 1 : 0;
  return s;
}

template <class S>
S make(float distance = 0.15f, float height = 0.02f) {
  S s;
  s.settings.distance = distance;
  s.settings.push_height = height;
  if constexpr (std::is_same_v<S, RandomPush>) s.settings.only_uncertain = true;  // see the threshold case
  return s;
}

bool same(const std::vector<Push>& a, const std::vector<Push>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].start != b[i].start || a[i].direction != b[i].direction || a[i].distance != b[i].distance ||
        a[i].object != b[i].object)
      return false;
  return true;
}
}  // namespace strategy_conformance

#define CLUTTEREST_STRATEGIES UncertaintyGuidedPush, RandomPush, ExposurePush, MemoryGuidedPush

TEMPLATE_TEST_CASE("strategy contract: valid pushes in the workspace, as configured, on objects with budget",
                   "[strategy][conformance]", CLUTTEREST_STRATEGIES) {
  STATIC_REQUIRE(InteractionStrategy<TestType>);
  using namespace strategy_conformance;
  test_scene::Scene s = scene();
  s.counts = {0, 2, 1};  // object 1 has spent its budget (2 per object)
  for (const auto& [distance, height] : {std::pair{0.15f, 0.02f}, std::pair{0.08f, 0.035f}}) {
    const TestType strategy = make<TestType>(distance, height);
    for (std::uint64_t seed = 0; seed < 10; ++seed) {
      const std::vector<Push> c = strategy.candidates(s.context(0, {}, seed));
      REQUIRE(!c.empty());
      for (const Push& p : c) {
        CHECK_NOTHROW(check_push(p));
        CHECK(p.distance == Approx(distance));
        CHECK(p.start.z() == Approx(height));
        CHECK(s.uncertainty.grid.contains(p.start.x(), p.start.y()));
        CHECK(s.uncertainty.grid.contains(p.end().x(), p.end().y()));
        CHECK((p.object == 0 || p.object == 2));
      }
    }
  }
}

TEMPLATE_TEST_CASE("strategy contract: nothing to push when every budget is spent", "[strategy][conformance]",
                   CLUTTEREST_STRATEGIES) {
  using namespace strategy_conformance;
  test_scene::Scene s = scene();
  PushBudget budget;
  s.counts = {budget.per_object, budget.per_object, budget.per_object};
  CHECK(make<TestType>().candidates(s.context(0, budget, 3)).empty());
  budget.per_object = 0;
  s.counts = {0, 0, 0};
  CHECK(make<TestType>().candidates(s.context(0, budget, 3)).empty());
}

TEMPLATE_TEST_CASE("strategy contract: the same context and seed give the same candidates", "[strategy][conformance]",
                   CLUTTEREST_STRATEGIES) {
  using namespace strategy_conformance;
  const test_scene::Scene s = scene();
  const TestType a = make<TestType>(), b = make<TestType>();
  for (std::uint64_t seed : {0ull, 1ull, 99ull})
    CHECK(same(a.candidates(s.context(0, {}, seed)), b.candidates(s.context(0, {}, seed))));
}

// ExposurePush is not here: it scores pushes of every pushable object, a certain one included (it
// may cover another's hidden part), and relies on the explorer's stop rule (stop_reason) when
// every object is certain. RandomPush targets uncertain objects only with only_uncertain (make()).
TEMPLATE_TEST_CASE("strategy contract: no target below the threshold", "[strategy][conformance]", UncertaintyGuidedPush,
                   RandomPush, MemoryGuidedPush) {
  using namespace strategy_conformance;
  const test_scene::Scene s = scene();
  PushBudget budget;
  budget.threshold = 1.0f;  // every object's mean is below
  CHECK(make<TestType>().candidates(s.context(0, budget, 5)).empty());
  // Object 2 (mean about 0.38) below, objects 0 and 1 above: object 2 is never a target.
  budget.threshold = 0.4f;
  REQUIRE(s.uncertainty.objects[2].mean < 0.4f);
  REQUIRE(s.uncertainty.objects[0].mean >= 0.4f);
  for (std::uint64_t seed = 0; seed < 10; ++seed)
    for (const Push& p : make<TestType>().candidates(s.context(0, budget, seed))) CHECK(p.object != 2);
}
