#pragma once
// Rank statistics of an uncertainty against what it should predict (docs/uncertainty.md):
//   spearman  the Pearson correlation of the average ranks (ties share their mean rank);
//   auroc     the probability that a positive scores above a negative, ties counting one half
//             (the Mann-Whitney U statistic over n_pos * n_neg);
//   median    of the finite values.
// Non-finite pairs are skipped; NaN when too little is left to say anything.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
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

}  // namespace clutterest
