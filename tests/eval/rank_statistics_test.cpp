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

namespace {
// Brute force: every one of the 2^n sign assignments of the observed |d| ranks.
double brute_signed_rank_p(const std::vector<double>& d) {
  std::vector<double> a;
  std::vector<bool> pos;
  for (double x : d)
    if (x != 0.0) a.push_back(std::abs(x)), pos.push_back(x > 0.0);
  const std::vector<double> r = average_ranks(a);
  double w = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (pos[i]) w += r[i];
  const std::size_t n = r.size();
  double below = 0.0, above = 0.0;
  for (std::size_t mask = 0; mask < (std::size_t{1} << n); ++mask) {
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      if (mask >> i & 1u) s += r[i];
    if (s <= w + 1e-9) below += 1.0;
    if (s >= w - 1e-9) above += 1.0;
  }
  const double all = static_cast<double>(std::size_t{1} << n);
  return std::min(1.0, 2.0 * std::min(below, above) / all);
}
}  // namespace

TEST_CASE("wilcoxon_signed_rank: exact p-values, analytic and against every sign assignment", "[stats]") {
  // All n positive: only one of 2^n assignments reaches W+ = n(n+1)/2.
  const SignedRankTest five = wilcoxon_signed_rank({0.3, 0.1, 0.5, 0.2, 0.4});
  CHECK(five.n == 5);
  CHECK(five.w_plus == 15.0);
  CHECK(five.p == Approx(2.0 / 32.0).epsilon(1e-12));
  CHECK(wilcoxon_signed_rank({-1, -2, -3, -4, -5, -6}).p == Approx(2.0 / 64.0).epsilon(1e-12));
  CHECK(wilcoxon_signed_rank({-1, -2, -3, -4, -5, -6}).w_plus == 0.0);
  // Symmetric data: p = 1; zeros and NaN are dropped.
  const SignedRankTest sym = wilcoxon_signed_rank({1, -1, 2, -2, 0, std::nan("")});
  CHECK(sym.n == 4);
  CHECK(sym.p == Approx(1.0));
  CHECK(std::isnan(wilcoxon_signed_rank({0.0, 0.0}).p));
  // Random differences with ties, against brute force.
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> d(3 + static_cast<std::size_t>(trial % 12));
    for (double& x : d) x = std::round((rng.uniform() - 0.35) * 8.0) / 4.0;  // ties and zeros
    const SignedRankTest t = wilcoxon_signed_rank(d);
    if (t.n == 0) continue;
    CHECK(t.p == Approx(brute_signed_rank_p(d)).epsilon(1e-9));
  }
}

TEST_CASE("holm: the step-down adjustment", "[stats]") {
  const std::vector<double> adj = holm({0.01, 0.04, 0.03, 0.005});
  // Sorted 0.005, 0.01, 0.03, 0.04 -> 4 x 0.005, 3 x 0.01, 2 x 0.03, max(0.06, 0.04).
  REQUIRE(adj.size() == 4);
  CHECK(adj[3] == Approx(0.02));
  CHECK(adj[0] == Approx(0.03));
  CHECK(adj[2] == Approx(0.06));
  CHECK(adj[1] == Approx(0.06));
  const std::vector<double> capped = holm({0.5, std::nan(""), 0.6});
  CHECK(capped[0] == Approx(1.0));
  CHECK(capped[2] == Approx(1.0));
  CHECK(std::isnan(capped[1]));
  CHECK_THROWS_AS(holm({1.5}), Error);
}
