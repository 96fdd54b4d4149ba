#include "clutterest/eval/statistics.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace clutterest;

TEST_CASE("bootstrap: identical scenes give a zero-width interval at the exact mean", "[statistics]") {
  const std::vector<SceneSum> s(8, SceneSum{3.0, 2.0});
  const Interval i = bootstrap_pooled_mean(s, 1, 500);
  CHECK(i.mean == 1.5);
  CHECK(i.lo == 1.5);
  CHECK(i.hi == 1.5);
}

TEST_CASE("bootstrap: the pooled mean weighs scenes by their object count", "[statistics]") {
  const std::vector<SceneSum> s = {{10.0, 10.0}, {0.0, 30.0}};
  const Interval i = bootstrap_pooled_mean(s, 3, 2000);
  CHECK(i.mean == 0.25);
  CHECK(i.lo >= 0.0);
  CHECK(i.hi <= 1.0);
  CHECK(i.lo < i.mean);
  CHECK(i.hi > i.mean);
  CHECK(bootstrap_pooled_mean(s, 3, 2000).lo == i.lo);  // seeded
}

TEST_CASE("bootstrap: a paired difference cancels the scene effect", "[statistics]") {
  // Scenes differ a lot, but b is always a minus 0.5 per object: the paired interval is exact.
  std::vector<SceneSum> a, b;
  for (int i = 0; i < 10; ++i) {
    a.push_back({static_cast<double>(i * i) * 4.0, 4.0});
    b.push_back({static_cast<double>(i * i) * 4.0 - 2.0, 4.0});
  }
  const Interval d = bootstrap_paired_difference(a, b, 5, 1000);
  CHECK(d.mean == Approx(0.5));
  CHECK(d.lo == Approx(0.5));
  CHECK(d.hi == Approx(0.5));
  // Unpaired, the same data gives wide intervals that overlap.
  const Interval ia = bootstrap_pooled_mean(a, 5, 1000), ib = bootstrap_pooled_mean(b, 5, 1000);
  CHECK(ia.lo < ib.hi);
  CHECK_THROWS_AS(bootstrap_paired_difference(a, {}, 1), Error);
}
