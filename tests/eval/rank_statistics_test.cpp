#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/eval/rank_statistics.hpp"

using namespace clutterest;

namespace {
// Brute force: pairs (positive, negative) with the positive above, ties one half.
double auroc_pairs(const std::vector<double>& s, const std::vector<bool>& p) {
  double wins = 0.0, pairs = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = 0; j < s.size(); ++j)
      if (p[i] && !p[j]) pairs += 1.0, wins += s[i] > s[j] ? 1.0 : (s[i] == s[j] ? 0.5 : 0.0);
  return wins / pairs;
}
}  // namespace

TEST_CASE("rank statistics: exact values on small cases", "[rank_statistics]") {
  CHECK(average_ranks({10, 30, 20, 20}) == std::vector<double>{1.0, 4.0, 2.5, 2.5});
  CHECK(spearman({1, 2, 3, 4}, {10, 20, 30, 40}) == Approx(1.0));
  CHECK(spearman({1, 2, 3, 4}, {4, 3, 2, 1}) == Approx(-1.0));
  CHECK(spearman({1, 2, 3, 4, 5}, {1, 4, 9, 16, 25}) == Approx(1.0));  // monotone, not linear
  // d = (0, 0, 1, -1, 0): rho = 1 - 6 * 2 / (5 * 24) = 0.9
  CHECK(spearman({1, 2, 3, 4, 5}, {1, 2, 4, 3, 5}) == Approx(0.9));
  CHECK(std::isnan(spearman({1, 1, 1}, {1, 2, 3})));
  CHECK(std::isnan(spearman({1, 2}, {1, 2})));
  // NaN pairs are skipped.
  CHECK(spearman({1, NAN, 2, 3}, {1, 5, 2, 3}) == Approx(1.0));
  CHECK(auroc({0.9, 0.8, 0.1, 0.2}, {true, true, false, false}) == Approx(1.0));
  CHECK(auroc({0.1, 0.2, 0.9, 0.8}, {true, true, false, false}) == Approx(0.0));
  CHECK(auroc({0.5, 0.5}, {true, false}) == Approx(0.5));
  CHECK(std::isnan(auroc({0.5, 0.6}, {true, true})));
  CHECK(median({3, 1, 2}) == 2.0);
  CHECK(median({4, 1, 3, 2}) == 2.5);
  CHECK(median({NAN, 7}) == 7.0);
  CHECK(std::isnan(median({})));
  CHECK_THROWS_AS(spearman({1, 2, 3}, {1, 2}), Error);
  CHECK_THROWS_AS(auroc({1, 2}, {true}), Error);
}

TEST_CASE("rank statistics: AUROC equals the brute-force pair count, with ties", "[rank_statistics]") {
  Rng rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> s;
    std::vector<bool> p;
    for (int i = 0; i < 30; ++i) {
      s.push_back(std::round(rng.uniform(0.0, 5.0)));  // coarse: many ties
      p.push_back(rng.uniform(0.0, 1.0) < 0.4);
    }
    p[0] = true, p[1] = false;
    CHECK(auroc(s, p) == Approx(auroc_pairs(s, p)).epsilon(1e-12));
  }
}

TEST_CASE("rank statistics: Spearman equals Pearson of the ranks computed another way", "[rank_statistics]") {
  Rng rng(7);
  std::vector<double> x, y;
  for (int i = 0; i < 40; ++i) {
    x.push_back(rng.uniform(0.0, 1.0));
    y.push_back(x.back() + rng.normal(0.0, 0.3));
  }
  // Without ties: rank of i = 1 + number of values below it; rho = 1 - 6 sum d^2 / (n (n^2 - 1)).
  double d2 = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    double rx = 1.0, ry = 1.0;
    for (std::size_t j = 0; j < x.size(); ++j) rx += x[j] < x[i], ry += y[j] < y[i];
    d2 += (rx - ry) * (rx - ry);
  }
  const double n = static_cast<double>(x.size());
  CHECK(spearman(x, y) == Approx(1.0 - 6.0 * d2 / (n * (n * n - 1.0))).epsilon(1e-12));
}
