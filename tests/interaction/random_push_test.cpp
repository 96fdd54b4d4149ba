#include "clutterest/interaction/random_push.hpp"

#include <catch2/catch.hpp>

#include "test_scene.hpp"

using namespace clutterest;
using test_scene::Scene;
using test_scene::square;

static_assert(InteractionStrategy<RandomPush>);

TEST_CASE("random pushes are reproducible per seed and stay in the workspace", "[strategy]") {
  Scene s;
  s.estimates.push_back(square(2, 2, 8, [](int, int) { return 0.4f; }));  // in a corner
  s.estimates.push_back(square(250, 250, 12, [](int, int) { return 0.1f; }));
  s.estimates.push_back(square(480, 10, 6, [](int, int) { return 0.6f; }));  // near an edge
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

TEST_CASE("region random pushes start uniformly over the objects' box, counted to the nearest object", "[strategy]") {
  Scene s;
  s.estimates.push_back(square(100, 100, 10, [](int, int) { return 0.4f; }));
  s.estimates.push_back(square(200, 150, 10, [](int, int) { return 0.4f; }));
  s.build();
  RandomPush strat;
  strat.settings.start = RandomPush::Start::region;
  const MapGrid& g = s.uncertainty.grid;
  // The box of the footprints' pixel centres.
  const Vec2 lo = g.centre(100, 100), hi = g.centre(209, 159);
  const Vec2 bl = lo.cwiseMin(hi), bh = lo.cwiseMax(hi);
  int off_footprint = 0, n = 0;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const auto a = strat.candidates(s.context(0, {}, seed));
    const auto b = strat.candidates(s.context(0, {}, seed));
    REQUIRE(a.size() == 8);
    for (std::size_t i = 0; i < a.size(); ++i) {
      const Push& p = a[i];
      CHECK(p.start == b[i].start);
      check_push(p);
      CHECK(p.start.x() >= bl.x() - 1e-6f);
      CHECK(p.start.x() <= bh.x() + 1e-6f);
      CHECK(p.start.y() >= bl.y() - 1e-6f);
      CHECK(p.start.y() <= bh.y() + 1e-6f);
      // Nearest footprint, by brute force over both squares.
      float best = 1e9f;
      int nearest = -1;
      for (int k = 0; k < 2; ++k)
        for (int px : s.uncertainty.objects[static_cast<std::size_t>(k)].pixels) {
          const float d = (g.centre(px) - p.start.head<2>()).squaredNorm();
          if (d < best) {
            best = d;
            nearest = k;
          }
        }
      CHECK(p.object == nearest);
      int u = 0, v = 0;
      REQUIRE(g.pixel(p.start.x(), p.start.y(), u, v));
      off_footprint += s.uncertainty.owner(u, v) == 0;
      ++n;
    }
  }
  // The two 10 x 10 squares cover 200 of the box's 110 x 60 pixels: most starts miss them.
  CHECK(off_footprint > n / 2);
}
