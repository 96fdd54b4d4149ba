#pragma once
// Rank statistics of an uncertainty against what it should predict (docs/uncertainty.md):
//   spearman  the Pearson correlation of the average ranks (ties share their mean rank);
//   auroc     the probability that a positive scores above a negative, ties counting one half
//             (the Mann-Whitney U statistic over n_pos * n_neg);
//   median    of the finite values;
//   wilcoxon_signed_rank  the two-sided exact test of paired differences (zeros dropped, ties
//             sharing their mean rank, the exact permutation distribution of those ranks);
//   holm      Holm's step-down adjustment of several p-values.
// Non-finite pairs are skipped; NaN when too little is left to say anything.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"

namespace clutterest {

/// Average ranks (1-based) of `v`: tied values share the mean of their ranks.
inline std::vector<double> average_ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size(), 0.0);
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double r = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = r;
    i = j + 1;
  }
  return rank;
}

/// Spearman's rank correlation of the finite pairs (x[i], y[i]); NaN with fewer than 3 pairs or
/// when either side is constant.
inline double spearman(const std::vector<double>& x, const std::vector<double>& y) {
  CLUTTEREST_CHECK(x.size() == y.size(), "spearman: the two samples differ in size");
  std::vector<double> a, b;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(y[i])) a.push_back(x[i]), b.push_back(y[i]);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (a.size() < 3) return nan;
  const std::vector<double> ra = average_ranks(a), rb = average_ranks(b);
  const double mean = 0.5 * static_cast<double>(a.size() + 1);
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (ra[i] - mean) * (rb[i] - mean);
    saa += (ra[i] - mean) * (ra[i] - mean);
    sbb += (rb[i] - mean) * (rb[i] - mean);
  }
  if (saa <= 0.0 || sbb <= 0.0) return nan;
  return sab / std::sqrt(saa * sbb);
}

/// Area under the ROC curve of `score` for `positive` (finite scores only); NaN without both a
/// positive and a negative.
inline double auroc(const std::vector<double>& score, const std::vector<bool>& positive) {
  CLUTTEREST_CHECK(score.size() == positive.size(), "auroc: need one label per score");
  std::vector<double> s;
  std::vector<bool> p;
  for (std::size_t i = 0; i < score.size(); ++i)
    if (std::isfinite(score[i])) s.push_back(score[i]), p.push_back(positive[i]);
  const std::vector<double> r = average_ranks(s);
  double pos = 0.0, rank_sum = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (p[i]) pos += 1.0, rank_sum += r[i];
  const double neg = static_cast<double>(s.size()) - pos;
  if (pos == 0.0 || neg == 0.0) return std::numeric_limits<double>::quiet_NaN();
  return (rank_sum - pos * (pos + 1.0) / 2.0) / (pos * neg);  // Mann-Whitney U / (n+ n-)
}

/// Median of the finite values (the mean of the middle two for an even count); NaN if none.
inline double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct SignedRankTest {
  std::size_t n = 0;                                         ///< non-zero finite differences
  double w_plus = std::numeric_limits<double>::quiet_NaN();  ///< sum of the ranks of the positive ones
  double p = std::numeric_limits<double>::quiet_NaN();       ///< two-sided, exact
};

/// Wilcoxon's signed-rank test of paired differences `d` against a zero median: ranks of |d|
/// (ties: mean rank), W+ = sum of the positive ones' ranks; p = 2 min(P(W+ <= w), P(W+ >= w)),
/// at most 1, from the exact distribution of W+ under random signs of the observed ranks (a
/// dynamic programme over the doubled ranks, exact with ties). NaN p when no difference is left.
inline SignedRankTest wilcoxon_signed_rank(const std::vector<double>& d) {
  std::vector<double> a;
  std::vector<bool> pos;
  for (const double x : d)
    if (std::isfinite(x) && x != 0.0) a.push_back(std::abs(x)), pos.push_back(x > 0.0);
  SignedRankTest t;
  t.n = a.size();
  if (a.empty()) return t;
  CLUTTEREST_CHECK(a.size() <= 5000, "wilcoxon_signed_rank: at most 5000 differences");
  const std::vector<double> r = average_ranks(a);
  std::vector<std::size_t> r2(r.size());  // doubled ranks are integers
  std::size_t total = 0, w2 = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    r2[i] = static_cast<std::size_t>(std::lround(2.0 * r[i]));
    total += r2[i];
    if (pos[i]) w2 += r2[i];
  }
  std::vector<double> prob(total + 1, 0.0);  // P(2 W+ = s)
  prob[0] = 1.0;
  std::size_t reach = 0;
  for (const std::size_t x : r2) {
    for (std::size_t s = reach + 1; s-- > 0;) {
      const double q = prob[s] * 0.5;
      prob[s] = q;
      prob[s + x] += q;
    }
    reach += x;
  }
  double below = 0.0, above = 0.0;
  for (std::size_t s = 0; s <= total; ++s) {
    if (s <= w2) below += prob[s];
    if (s >= w2) above += prob[s];
  }
  t.w_plus = 0.5 * static_cast<double>(w2);
  t.p = std::min(1.0, 2.0 * std::min(below, above));
  return t;
}

/// Holm's step-down adjustment: with p sorted ascending, adjusted p_(i) = max over j <= i of
/// min(1, (m - j + 1) p_(j)); returned in the input order. NaN stays NaN and does not count in m.
inline std::vector<double> holm(const std::vector<double>& p) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (std::isnan(p[i])) continue;
    CLUTTEREST_CHECK(p[i] >= 0.0 && p[i] <= 1.0, "holm: p-values must be in [0, 1], got " + std::to_string(p[i]));
    order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<double> out(p.size(), std::numeric_limits<double>::quiet_NaN());
  const double m = static_cast<double>(order.size());
  double run = 0.0;
  for (std::size_t j = 0; j < order.size(); ++j) {
    run = std::max(run, std::min(1.0, (m - static_cast<double>(j)) * p[order[j]]));
    out[order[j]] = run;
  }
  return out;
}

}  // namespace clutterest
