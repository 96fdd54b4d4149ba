#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/eval/calibration.hpp"

using namespace clutterest;

TEST_CASE("calibration: exact ECE, MCE and Brier on hand-made cases", "[calibration]") {
  SECTION("a calibrated bin has no gap") {
    ReliabilityAccumulator a(10);
    for (int i = 0; i < 4; ++i) a.add(0.25, i == 0 ? 1.0 : 0.0);  // 1 of 4 positive at 0.25
    const Reliability r = a.result();
    CHECK(r.count == 4);
    CHECK(r.ece == Approx(0.0).margin(1e-12));
    CHECK(r.bins[2].count == 4);
    CHECK(r.bins[2].positive_rate == Approx(0.25));
    CHECK(r.brier == Approx((0.75 * 0.75 + 3 * 0.25 * 0.25) / 4.0));
  }
  SECTION("always sure, always wrong") {
    ReliabilityAccumulator a(10);
    for (int i = 0; i < 5; ++i) a.add(1.0, 0.0);
    const Reliability r = a.result();
    CHECK(r.bins.back().count == 5);  // confidence 1 falls in the last bin
    CHECK(r.ece == Approx(1.0));
    CHECK(r.mce == Approx(1.0));
    CHECK(r.brier == Approx(1.0));
  }
  SECTION("two bins, weighted by their counts") {
    // 3 queries at 0.9 (2 positive: gap 0.9 - 2/3), 1 query at 0.1 (positive: gap 0.9).
    ReliabilityAccumulator a(5);
    a.add(0.9, 1.0);
    a.add(0.9, 1.0);
    a.add(0.9, 0.0);
    a.add(0.1, 1.0);
    const Reliability r = a.result();
    const double g1 = 0.9 - 2.0 / 3.0, g2 = 0.9;
    CHECK(r.ece == Approx((3.0 * g1 + 1.0 * g2) / 4.0));
    CHECK(r.mce == Approx(g2));
    CHECK(r.mean_confidence == Approx(2.8 / 4.0));
    CHECK(r.positive_rate == Approx(0.75));
    CHECK(r.bins[0].lo == 0.0);
    CHECK(r.bins[4].hi == 1.0);
    CHECK(r.bins[4].lo == Approx(0.8));
  }
}

TEST_CASE(
    "calibration: labels drawn with the stated probability give a small ECE, a biased "
    "confidence a known one",
    "[calibration]") {
  Rng rng(7);
  ReliabilityAccumulator fair(10), biased(10);
  for (int i = 0; i < 200000; ++i) {
    const double c = rng.uniform(0.0, 1.0);
    const double y = rng.uniform(0.0, 1.0) < c ? 1.0 : 0.0;
    fair.add(c, y);
    biased.add(0.5 * c, y);  // reports half the true probability: gap = c_reported everywhere
  }
  CHECK(fair.result().ece < 0.01);
  // Gap of the biased one: E|2c - c| over c ~ U(0, 0.5) = 0.25.
  CHECK(biased.result().ece == Approx(0.25).margin(0.01));
}

TEST_CASE("calibration: merging equals adding in one accumulator", "[calibration]") {
  Rng rng(11);
  ReliabilityAccumulator all(8), a(8), b(8);
  for (int i = 0; i < 1000; ++i) {
    const double c = rng.uniform(0.0, 1.0), y = rng.uniform(0.0, 1.0) < 0.3 ? 1.0 : 0.0;
    all.add(c, y);
    (i % 3 == 0 ? a : b).add(c, y);
  }
  a.merge(b);
  const Reliability x = all.result(), y = a.result();
  CHECK(x.count == y.count);
  CHECK(x.ece == Approx(y.ece));
  CHECK(x.brier == Approx(y.brier));
  for (std::size_t k = 0; k < x.bins.size(); ++k) CHECK(x.bins[k].count == y.bins[k].count);
}

TEST_CASE("calibration: bad input is refused with a clear message", "[calibration]") {
  CHECK_THROWS_WITH(ReliabilityAccumulator(0), Catch::Contains("bins must be in [1, 1000]"));
  ReliabilityAccumulator a(10);
  CHECK_THROWS_WITH(a.add(1.5, 1.0), Catch::Contains("confidence must be in [0, 1]"));
  CHECK_THROWS_WITH(a.add(std::nan(""), 1.0), Catch::Contains("confidence must be in [0, 1]"));
  CHECK_THROWS_WITH(a.add(0.5, 0.5), Catch::Contains("label must be 0 or 1"));
  ReliabilityAccumulator b(5);
  CHECK_THROWS_WITH(a.merge(b), Catch::Contains("different bin counts"));
  CHECK(a.result().count == 0);  // nothing was added by the refused calls
}
