#include "clutterest/interaction/uncertainty_guided.hpp"

#include <catch2/catch.hpp>

#include "test_scene.hpp"

using namespace clutterest;
using test_scene::Scene;
using test_scene::square;

static_assert(InteractionStrategy<UncertaintyGuidedPush>);

namespace {
// Object 0: uniform 0.3. Object 1: a gradient in x (and a little in y), mean 0.4 + ..., max at
// pixel (u0 + 9, v0 + 9), min at (u0, v0). Object 2: certain (0.05).
Scene three_objects() {
  Scene s;
  s.estimates.push_back(square(100, 100, 10, [](int, int) { return 0.3f; }));
  s.estimates.push_back(square(300, 200, 10, [](int i, int j) { return 0.3f + 0.02f * i + 0.001f * j; }));
  s.estimates.push_back(square(200, 400, 10, [](int, int) { return 0.05f; }));
  s.build();
  return s;
}
}  // namespace

TEST_CASE("guided push: Eq. (8) object, Eq. (9) start and direction", "[strategy]") {
  Scene s = three_objects();
  const auto& g = s.uncertainty.grid;
  REQUIRE(s.uncertainty.objects[1].mean > s.uncertainty.objects[0].mean);
  UncertaintyGuidedPush strat;
  const auto c = strat.candidates(s.context());
  REQUIRE(c.size() == 2);  // object 2 is below the threshold
  const Push& p = c[0];
  CHECK(p.object == 1);
  const Vec2 start = g.centre(309, 209), target = g.centre(300, 200);
  CHECK((p.start.head<2>() - start).norm() < 1e-6f);
  CHECK(p.start.z() == Approx(0.02f));
  CHECK((p.direction.head<2>() - (target - start).normalized()).norm() < 1e-5f);
  CHECK(p.direction.z() == 0.0f);
  CHECK(p.distance == Approx(0.15f));
  CHECK(c[1].object == 0);
  check_push(p);

  // Fig. 4 reading: start at the minimum, towards the maximum.
  strat.settings.reading = UncertaintyGuidedPush::Reading::figure4;
  const Push q = strat.candidates(s.context())[0];
  CHECK((q.start.head<2>() - target).norm() < 1e-6f);
  CHECK((q.direction.head<2>() - (start - target).normalized()).norm() < 1e-5f);

  strat.settings.max_candidates = 1;
  CHECK(strat.candidates(s.context()).size() == 1);
}

TEST_CASE("guided push respects budgets and the stop rule", "[strategy]") {
  Scene s = three_objects();
  UncertaintyGuidedPush strat;
  s.counts = {0, 2, 0};  // object 1 used its two pushes
  auto c = strat.candidates(s.context());
  REQUIRE(c.size() == 1);
  CHECK(c[0].object == 0);
  s.counts = {2, 2, 0};
  CHECK(strat.candidates(s.context()).empty());
  CHECK(stop_reason(s.context()) == StopReason::none);
  CHECK(stop_reason(s.context(10)) == StopReason::total_budget);
  PushBudget loose;
  loose.threshold = 0.9f;  // everything is below: stop
  CHECK(stop_reason(s.context(0, loose)) == StopReason::all_certain);
  // Uniform footprint: the push goes from the start through the centroid.
  Scene u;
  u.estimates.push_back(square(250, 250, 5, [](int, int) { return 0.5f; }));
  u.build();
  const Push p = strat.candidates(u.context())[0];
  const Vec2 centre = test_scene::footprint_centroid(u.uncertainty.grid, u.uncertainty.objects[0]);
  CHECK((p.direction.head<2>() - (centre - p.start.head<2>()).normalized()).norm() < 1e-5f);
}
