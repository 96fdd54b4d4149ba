#include "clutterest/interaction/random_push.hpp"

#include <catch2/catch.hpp>

#include "test_scene.hpp"

using namespace clutterest;
using test_scene::Scene;
using test_scene::square;

static_assert(InteractionStrategy<RandomPush>);

TEST_CASE("random pushes are reproducible per seed and stay in the workspace", "[strategy]") {
  Scene s;
  s.estimates.push_back(square(2, 2, 8, [](int, int) { return 0.4f; }));      // in a corner
  s.estimates.push_back(square(250, 250, 12, [](int, int) { return 0.1f; }));
  s.estimates.push_back(square(480, 10, 6, [](int, int) { return 0.6f; }));   // near an edge
  s.build();
  RandomPush strat;
  const auto a = strat.candidates(s.context(0, {}, 42));
  const auto b = strat.candidates(s.context(0, {}, 42));
  const auto c = strat.candidates(s.context(0, {}, 43));
  REQUIRE(a.size() == 8);
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].start == b[i].start);
    CHECK(a[i].direction == b[i].direction);
    CHECK(a[i].object == b[i].object);
    differs = differs || !(a[i].start == c[i].start);
  }
  CHECK(differs);
  const MapGrid& g = s.uncertainty.grid;
  std::vector<int> picked(3, 0);
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    for (const Push& p : strat.candidates(s.context(0, {}, seed))) {
      check_push(p);
      CHECK(p.distance == Approx(0.15f));
      REQUIRE(p.object >= 0);
      ++picked[static_cast<std::size_t>(p.object)];
      // The start lies on the object's footprint, the end on the grid.
      int u = 0, v = 0;
      REQUIRE(g.pixel(p.start.x(), p.start.y(), u, v));
      CHECK(s.uncertainty.owner(u, v) == p.object + 1);
      CHECK(g.contains(p.end().x(), p.end().y()));
    }
  }
  for (int n : picked) CHECK(n > 300);  // every object gets drawn
  // Budgets: exhausted objects are never drawn.
  s.counts = {2, 0, 2};
  for (const Push& p : strat.candidates(s.context(0, {}, 7))) CHECK(p.object == 1);
  strat.settings.only_uncertain = true;
  s.counts = {0, 0, 0};
  for (const Push& p : strat.candidates(s.context(0, {}, 7))) CHECK(p.object != 1);
}
