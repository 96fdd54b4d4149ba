#include "clutterest/interaction/exposure_push.hpp"

#include "clutterest/interaction/uncertainty_guided.hpp"

#include <catch2/catch.hpp>

#include "test_scene.hpp"

using namespace clutterest;
using test_scene::Scene;
using test_scene::square;

static_assert(InteractionStrategy<ExposurePush>);

namespace {
// A (pixels u 200-219, v 250-269) touches B (u 220-239) on its right. B's completed shape also
// reaches 5 pixels under A (u 215-219): those pixels are B's unseen part, hidden by A.
Scene touching_pair() {
  Scene s;
  s.estimates.push_back(square(200, 250, 20, [](int, int) { return 0.2f; }));
  ObjectEstimate b = test_scene::rect(215, 250, 25, 20, [](int, int) { return 0.3f; });
  s.estimates.push_back(b);
  s.build();
  // The observed instance map: A wins its own pixels (it is seen there), B the rest of its own.
  for (int v = 250; v < 270; ++v) {
    for (int u = 200; u < 220; ++u) s.heights.instance(u, v) = 1;
  }
  MapBuilder mb;
  mb.settings.splat_radius = 0;
  s.uncertainty = mb.uncertainty(s.estimates, s.heights);
  return s;
}
}  // namespace

TEST_CASE("exposure push: clearance, access and revealed uncertainty", "[strategy]") {
  Scene s = touching_pair();
  const auto& b = s.uncertainty.objects[1];
  int hidden = 0;
  for (auto seen : b.seen) hidden += seen ? 0 : 1;
  REQUIRE(hidden == 5 * 20);  // the part under A

  ExposurePush strat;
  strat.settings.max_candidates = 1000;
  const auto all = strat.scored(s.context());
  REQUIRE(!all.empty());
  const MapGrid& g = s.uncertainty.grid;
  const float travel = strat.settings.distance - strat.settings.standoff;
  bool saw_a_into_b = false, saw_a_up = false;
  for (const auto& c : all) {
    check_push(c.push);
    // Every start is accessible: no other object's pixel within the fingertip's reach.
    for (int idx = 0; idx < g.size(); ++idx) {
      const std::uint16_t l = s.heights.instance.data[static_cast<std::size_t>(idx)];
      if (l == 0) continue;
      CHECK((g.centre(idx) - c.push.start.head<2>()).norm() > 0.015f - 1e-4f);
    }
    CHECK(c.clearance >= 0.0f);
    CHECK(c.clearance <= travel + 1e-5f);
    if (c.push.object == 0 && c.push.direction.x() > 0.99f) {
      saw_a_into_b = true;  // A pushed into B: blocked at once, nothing predicted
      CHECK(c.clearance == 0.0f);
      CHECK(c.score == 0.0f);
    }
    if (c.push.object == 0 && c.push.direction.y() > 0.99f) {
      saw_a_up = true;  // A pushed up (+y) into free space: full clearance, B's hidden part shows
      CHECK(c.clearance == Approx(travel));
      CHECK(c.revealed == Approx(100 * 0.65f).epsilon(1e-4));
    }
    // A cannot be pushed towards -x: the pusher would have to descend onto B.
    if (c.push.object == 0) CHECK(c.push.direction.x() > -0.99f);
  }
  CHECK(saw_a_into_b);
  CHECK(saw_a_up);
  // Best first; the winner frees space.
  for (std::size_t i = 1; i < all.size(); ++i) CHECK(all[i - 1].score >= all[i].score);
  CHECK(all[0].clearance > 0.0f);
  CHECK(all[0].score > 0.0f);
  strat.settings.max_candidates = 3;
  CHECK(strat.candidates(s.context()).size() == 3);
  // Budgets: A exhausted -> only B.
  s.counts = {2, 0};
  for (const Push& p : strat.candidates(s.context())) CHECK(p.object == 1);
}

TEST_CASE("guided push, exposure aim: the Eq. (8) target, pushed from behind it, never over its occluder",
          "[strategy]") {
  Scene s = touching_pair();  // B (more uncertain) partly hidden under A
  const MapGrid& g = s.uncertainty.grid;
  UncertaintyGuidedPush paper;
  UncertaintyGuidedPush ours;
  ours.settings.reading = UncertaintyGuidedPush::Reading::exposure;
  const std::vector<Push> eq9 = paper.candidates(s.context());
  const std::vector<Push> c = ours.candidates(s.context());
  REQUIRE(c.size() == 2);
  CHECK(c[0].object == 1);  // Eq. (8): B first, as in the paper
  CHECK(c[1].object == 0);
  REQUIRE(eq9[0].object == 1);
  // Eq. (9) starts B's push at its uncertainty maximum, which lies under A (the occluder).
  int u = 0, v = 0;
  REQUIRE(g.pixel(eq9[0].start.x(), eq9[0].start.y(), u, v));
  CHECK(s.heights.instance(u, v) == 1);
  // The exposure aim starts where the fingertip can descend: away from every object's pixels.
  for (const Push& p : c) {
    check_push(p);
    CHECK(p.distance == Approx(paper.settings.distance));
    CHECK(p.start.z() == Approx(paper.settings.push_height));
    for (int idx = 0; idx < g.size(); ++idx)
      if (s.heights.instance.data[static_cast<std::size_t>(idx)] != 0)
        CHECK((g.centre(idx) - c[0].start.head<2>()).norm() > 0.015f - 1e-4f);
  }
  // B cannot be pushed away from A (+x: its start would be on A); its best push slides it into
  // free space and brings its hidden part out: B's unseen pixels are all under A.
  CHECK(c[0].direction.x() < 0.99f);
  ExposurePush e;
  const auto best = e.scored_for(s.context(), 1);
  REQUIRE(!best.empty());
  CHECK(best[0].push.start == c[0].start);
  CHECK(best[0].push.direction == c[0].direction);
  CHECK(best[0].clearance == Approx(e.settings.distance - e.settings.standoff));
  CHECK(best[0].revealed > 0.0f);
  for (const auto& sc : best) CHECK(sc.push.object == 1);
  // No direction free for the descent (only +x, onto A): B falls back to Eq. (9).
  ours.settings.exposure.directions = 1;
  const std::vector<Push> fallback = ours.candidates(s.context());
  REQUIRE(fallback.size() == 2);
  CHECK(fallback[0].start == eq9[0].start);
  CHECK(fallback[0].direction == eq9[0].direction);
  // Budgets: B exhausted -> only A; thresholds as in the paper's reading.
  s.counts = {0, 2};
  const std::vector<Push> only_a = ours.candidates(s.context());
  REQUIRE(only_a.size() == 1);
  CHECK(only_a[0].object == 0);
  CHECK(e.scored_for(s.context(), 1).empty());
  CHECK_THROWS_WITH(e.scored_for(s.context(), 2), Catch::Contains("out of range"));
  CHECK_THROWS_WITH(ours.push_for(s.uncertainty, 0), Catch::Contains("height map"));
}
