#include "clutterest/eval/statistics.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <utility>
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

TEST_CASE("least squares: a line is recovered exactly and its bootstrap has zero width", "[statistics]") {
  std::vector<double> x, y;
  for (int i = 0; i < 10; ++i) x.push_back(0.1 * i), y.push_back(1.0 + 2.0 * 0.1 * i);
  const LinearFit f = least_squares_line(x, y);
  CHECK(f.slope == Approx(2.0).margin(1e-12));
  CHECK(f.intercept == Approx(1.0).margin(1e-12));
  const Interval i = bootstrap_slope(x, y, {}, 7, 300);
  CHECK(i.mean == Approx(2.0).margin(1e-12));
  CHECK(i.lo == Approx(2.0).margin(1e-9));
  CHECK(i.hi == Approx(2.0).margin(1e-9));
}

TEST_CASE("least squares: the slope and intercept agree with Eigen's QR solution", "[statistics]") {
  Rng rng(11);
  const int n = 40;
  std::vector<double> x(n), y(n);
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    x[i] = rng.uniform(-1.0, 3.0);
    y[i] = 0.5 - 1.5 * x[i] + rng.normal(0.0, 0.3);
    a(i, 0) = 1.0, a(i, 1) = x[i], b(i) = y[i];
  }
  const Eigen::Vector2d beta = a.colPivHouseholderQr().solve(b);
  const LinearFit f = least_squares_line(x, y);
  CHECK(f.intercept == Approx(beta(0)).epsilon(1e-10));
  CHECK(f.slope == Approx(beta(1)).epsilon(1e-10));
}

TEST_CASE("bootstrap slope: the interval holds the true slope, excludes zero and narrows with more points",
          "[statistics]") {
  auto sample = [](int n, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<double> x(n), y(n);
    for (int i = 0; i < n; ++i) x[i] = rng.uniform(0.0, 1.0), y[i] = -3.0 * x[i] + rng.normal(0.0, 0.5);
    return std::pair{x, y};
  };
  const auto [x1, y1] = sample(60, 3);
  const auto [x4, y4] = sample(240, 4);
  const Interval small = bootstrap_slope(x1, y1, {}, 5, 2000);
  const Interval large = bootstrap_slope(x4, y4, {}, 5, 2000);
  CHECK(small.lo < -3.0);
  CHECK(small.hi > -3.0);
  CHECK(small.hi < 0.0);
  CHECK(large.lo < -3.0);
  CHECK(large.hi > -3.0);
  CHECK((large.hi - large.lo) < 0.75 * (small.hi - small.lo));
  // Seeded: the same input gives the same interval.
  const Interval again = bootstrap_slope(x1, y1, {}, 5, 2000);
  CHECK(again.lo == small.lo);
  CHECK(again.hi == small.hi);
}

TEST_CASE("bootstrap slope: strata keep every level in every draw", "[statistics]") {
  // Two levels, x = 0 and x = 1: with the strata, every draw's slope is a difference of the two
  // levels' resampled means, so it lies within [min(y1) - max(y0), max(y1) - min(y0)].
  const std::vector<double> x = {0, 0, 0, 1, 1, 1};
  const std::vector<double> y = {0.0, 0.2, 0.4, 1.0, 1.6, 2.2};
  const std::vector<int> strata = {0, 0, 0, 1, 1, 1};
  const Interval i = bootstrap_slope(x, y, strata, 9, 2000);
  CHECK(i.mean == Approx(1.6 - 0.2));
  CHECK(std::isfinite(i.lo));
  CHECK(std::isfinite(i.hi));
  CHECK(i.lo >= 1.0 - 0.4 - 1e-12);
  CHECK(i.hi <= 2.2 - 0.0 + 1e-12);
  CHECK(i.lo < i.mean);
  CHECK(i.hi > i.mean);
}

TEST_CASE("least squares: bad input is refused, no spread gives NaN", "[statistics]") {
  CHECK_THROWS_WITH(least_squares_line({1.0, 2.0}, {1.0}), Catch::Contains("same length"));
  CHECK_THROWS_WITH(least_squares_line({1.0, NAN}, {1.0, 2.0}), Catch::Contains("not finite"));
  CHECK_THROWS_WITH(bootstrap_slope({1.0, 2.0}, {1.0, 2.0}, {0}, 1, 10), Catch::Contains("stratum"));
  CHECK(std::isnan(least_squares_line({2.0, 2.0, 2.0}, {1.0, 2.0, 3.0}).slope));
  CHECK(std::isnan(bootstrap_slope({2.0, 2.0}, {1.0, 2.0}, {}, 1, 10).lo));
}
