#include "clutterest/interaction/uncertainty_guided.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <set>
#include <vector>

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

namespace {
// Five uncertain objects with distinct means (0.30 .. 0.70) and one certain one.
Scene five_objects() {
  Scene s;
  for (int k = 0; k < 5; ++k)
    s.estimates.push_back(square(60 + 80 * k, 100 + 60 * k, 8,
                                 [k](int i, int) { return 0.3f + 0.1f * static_cast<float>(k) + 0.001f * i; }));
  s.estimates.push_back(square(400, 400, 8, [](int, int) { return 0.05f; }));
  s.build();
  return s;
}
std::vector<int> objects_of(const std::vector<Push>& c) {
  std::vector<int> out;
  for (const Push& p : c) out.push_back(p.object);
  return out;
}
}  // namespace

TEST_CASE("guided push controls: a random order of the same targets, Eq. (9) kept", "[strategy]") {
  const Scene s = five_objects();
  UncertaintyGuidedPush eq8;
  const std::vector<Push> ranked = eq8.candidates(s.context());
  REQUIRE(objects_of(ranked) == std::vector<int>{4, 3, 2, 1, 0});  // Eq. (8); object 5 is certain
  UncertaintyGuidedPush shuffled;
  shuffled.settings.target = UncertaintyGuidedPush::Target::random;
  std::set<std::vector<int>> orders;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const std::vector<Push> c = shuffled.candidates(s.context(0, {}, seed));
    std::vector<int> order = objects_of(c);
    orders.insert(order);
    std::sort(order.begin(), order.end());
    REQUIRE(order == std::vector<int>{0, 1, 2, 3, 4});  // the same targets
    for (const Push& p : c) {                           // each with its Eq. (9) push
      const Push& same = ranked[static_cast<std::size_t>(4 - p.object)];
      CHECK(p.start == same.start);
      CHECK(p.direction == same.direction);
    }
    CHECK(objects_of(shuffled.candidates(s.context(0, {}, seed))) == objects_of(c));  // same seed, same order
  }
  CHECK(orders.size() >= 10);  // 120 orders possible: 20 seeds give many
  std::map<int, int> first;    // each target leads in some seeds
  for (const auto& o : orders) ++first[o.front()];
  CHECK(first.size() == 5);
  shuffled.settings.max_candidates = 2;
  CHECK(shuffled.candidates(s.context(0, {}, 3)).size() == 2);
}

TEST_CASE("guided push controls: a random aim starts on the target's footprint, any direction", "[strategy]") {
  const Scene s = five_objects();
  const MapGrid& g = s.uncertainty.grid;
  UncertaintyGuidedPush aim;
  aim.settings.reading = UncertaintyGuidedPush::Reading::random;
  double sx = 0.0, sy = 0.0;
  std::set<int> starts;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const std::vector<Push> c = aim.candidates(s.context(0, {}, seed));
    REQUIRE(objects_of(c) == std::vector<int>{4, 3, 2, 1, 0});  // Eq. (8) kept
    for (const Push& p : c) {
      check_push(p);
      const ObjectFootprint& fp = s.uncertainty.objects[static_cast<std::size_t>(p.object)];
      bool on = false;
      for (int px : fp.pixels) on = on || (g.centre(px) - p.start.head<2>()).norm() < 1e-6f;
      REQUIRE(on);
      REQUIRE(g.contains(p.end().x(), p.end().y()));
      CHECK(p.distance == Approx(0.15f));
      CHECK(p.start.z() == Approx(0.02f));
    }
    const Push& p = c.front();
    sx += p.direction.x(), sy += p.direction.y();
    for (int px : s.uncertainty.objects[4].pixels)
      if ((g.centre(px) - p.start.head<2>()).norm() < 1e-6f) starts.insert(px);
    CHECK(c.front().start == aim.candidates(s.context(0, {}, seed)).front().start);  // reproducible
  }
  CHECK(std::abs(sx / 200) < 0.15);  // directions spread round the circle (mean of 200 unit vectors)
  CHECK(std::abs(sy / 200) < 0.15);
  CHECK(starts.size() >= 40);  // of the footprint's 64 pixels, not only the arg-max
  CHECK_THROWS_WITH(aim.push_for(s.uncertainty, 0), Catch::Contains("draws"));
}
