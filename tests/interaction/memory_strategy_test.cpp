#include "clutterest/interaction/memory_strategy.hpp"

#include <catch2/catch.hpp>

#include "test_scene.hpp"

using namespace clutterest;
using test_scene::Scene;
using test_scene::square;

namespace {
// Three 10 x 10 pixel objects, each with a uniform fused value; `seen` decides per object and
// pixel column whether the footprint counts as seen (as the memory map would mark it).
Scene scene(float u1, float u2, float u3) {
  Scene s;
  s.estimates.push_back(square(100, 100, 10, [=](int, int) { return u1; }));
  s.estimates.push_back(square(130, 100, 10, [=](int i, int) { return u2 + 0.01f * static_cast<float>(i); }));
  s.estimates.push_back(square(160, 100, 10, [=](int, int) { return u3; }));
  s.build();
  return s;
}
void mark_seen(Scene& s, std::size_t k, int first_col, int last_col, bool seen = true) {
  ObjectFootprint& fp = s.uncertainty.objects[k];
  for (std::size_t j = 0; j < fp.pixels.size(); ++j) {
    const int col = static_cast<int>(j % 10);
    if (col >= first_col && col <= last_col) fp.seen[j] = seen ? 1 : 0;
  }
}
}  // namespace

TEST_CASE("memory-guided push: regions already seen are not worth a push", "[memory_strategy]") {
  Scene s = scene(0.6f, 0.4f, 0.5f);
  // Everything seen now (build() marks the visible squares seen): nothing left to learn.
  MemoryGuidedPush p;
  CHECK(p.candidates(s.context()).empty());
  // With the fallback, the paper's choice comes back (object 0, highest mean).
  p.settings.fallback_to_guided = true;
  const auto fb = p.candidates(s.context());
  REQUIRE(!fb.empty());
  CHECK(fb[0].object == 0);
  p.settings.fallback_to_guided = false;

  // Object 1: its right half (columns 5-9) never seen; object 2: column 0 never seen.
  mark_seen(s, 1, 5, 9, false);
  mark_seen(s, 2, 0, 0, false);
  const std::vector<float> v = MemoryGuidedPush::unseen_values(s.uncertainty);
  CHECK(v[0] == Approx(0.0f));
  CHECK(v[1] == Approx(0.5f * (0.4f + 0.07f)));  // mean of 0.45..0.49 over half the pixels
  CHECK(v[2] == Approx(0.1f * 0.5f));
  const auto c = p.candidates(s.context());
  REQUIRE(c.size() == 2);
  CHECK(c[0].object == 1);  // most unseen uncertainty first, although object 0's mean is higher
  CHECK(c[1].object == 2);
  // Eq. (9) on the unseen pixels: start at the unseen maximum (column 9), towards the minimum
  // (column 0): along -x.
  const Vec2 start = s.uncertainty.grid.centre(139, 100);
  CHECK(c[0].start.x() == Approx(start.x()));
  CHECK(c[0].start.y() == Approx(start.y()));
  CHECK(c[0].direction.x() == Approx(-1.0f));
  CHECK(c[0].distance == Approx(0.15f));
  // min_value filters small remainders; budgets apply as for the paper's strategy.
  p.settings.min_value = 0.1f;
  REQUIRE(p.candidates(s.context()).size() == 1);
  s.counts[1] = 2;  // object 1's budget is spent
  CHECK(p.candidates(s.context()).empty());
}

TEST_CASE("memory-guided push: objects below the threshold are not targets", "[memory_strategy]") {
  Scene s = scene(0.1f, 0.05f, 0.12f);
  mark_seen(s, 0, 0, 9, false);
  MemoryGuidedPush p;
  CHECK(p.candidates(s.context()).empty());  // all means < 0.15 (the paper's eligibility)
  PushBudget b;
  b.threshold = 0.05f;
  const auto c = p.candidates(s.context(0, b));
  REQUIRE(c.size() == 1);
  CHECK(c[0].object == 0);
}
