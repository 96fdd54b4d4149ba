#pragma once
// Intervals for the experiment tables (docs/reproduction.md, "Statistics"): a percentile
// bootstrap over scenes of a pooled per-object mean, and of a paired difference between two
// methods run on the same scenes. Seeded: the same input gives the same interval.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"

namespace clutterest {

/// One scene's contribution to a pooled mean: the sum of its per-object values and their count.
struct SceneSum {
  double sum = 0.0;
  double count = 0.0;
};

struct Interval {
  double mean = std::numeric_limits<double>::quiet_NaN();  ///< the pooled estimate itself
  double lo = std::numeric_limits<double>::quiet_NaN();
  double hi = std::numeric_limits<double>::quiet_NaN();
};

namespace detail {
inline double pooled(const std::vector<SceneSum>& s, const std::vector<std::size_t>* pick) {
  double a = 0.0, n = 0.0;
  const std::size_t m = pick ? pick->size() : s.size();
  for (std::size_t i = 0; i < m; ++i) {
    const SceneSum& x = s[pick ? (*pick)[i] : i];
    a += x.sum;
    n += x.count;
  }
  return n > 0.0 ? a / n : std::numeric_limits<double>::quiet_NaN();
}

inline double percentile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
}
}  // namespace detail

/// Pooled mean (sum of sums / sum of counts) and its `level` percentile-bootstrap interval from
/// `resamples` draws of the scenes with replacement.
inline Interval bootstrap_pooled_mean(const std::vector<SceneSum>& scenes, std::uint64_t seed,
                                      int resamples = 2000, double level = 0.95) {
  CLUTTEREST_CHECK(resamples >= 1, "bootstrap_pooled_mean: resamples must be >= 1");
  CLUTTEREST_CHECK(level > 0.0 && level < 1.0, "bootstrap_pooled_mean: level must be in (0, 1)");
  Interval r;
  if (scenes.empty()) return r;
  r.mean = detail::pooled(scenes, nullptr);
  Rng rng(seed);
  std::vector<double> draws(static_cast<std::size_t>(resamples));
  std::vector<std::size_t> pick(scenes.size());
  for (double& d : draws) {
    for (std::size_t& p : pick) p = rng.below(scenes.size());
    d = detail::pooled(scenes, &pick);
  }
  r.lo = detail::percentile(draws, 0.5 * (1.0 - level));
  r.hi = detail::percentile(draws, 1.0 - 0.5 * (1.0 - level));
  return r;
}

/// Paired difference a - b of two pooled means over the same scenes (scene i of `a` and of `b`
/// are the same scene), with its bootstrap interval (scenes resampled together).
inline Interval bootstrap_paired_difference(const std::vector<SceneSum>& a, const std::vector<SceneSum>& b,
                                            std::uint64_t seed, int resamples = 2000, double level = 0.95) {
  CLUTTEREST_CHECK(a.size() == b.size(), "bootstrap_paired_difference: both methods need the same scenes");
  CLUTTEREST_CHECK(resamples >= 1, "bootstrap_paired_difference: resamples must be >= 1");
  CLUTTEREST_CHECK(level > 0.0 && level < 1.0, "bootstrap_paired_difference: level must be in (0, 1)");
  Interval r;
  if (a.empty()) return r;
  r.mean = detail::pooled(a, nullptr) - detail::pooled(b, nullptr);
  Rng rng(seed);
  std::vector<double> draws(static_cast<std::size_t>(resamples));
  std::vector<std::size_t> pick(a.size());
  for (double& d : draws) {
    for (std::size_t& p : pick) p = rng.below(a.size());
    d = detail::pooled(a, &pick) - detail::pooled(b, &pick);
  }
  r.lo = detail::percentile(draws, 0.5 * (1.0 - level));
  r.hi = detail::percentile(draws, 1.0 - 0.5 * (1.0 - level));
  return r;
}

}  // namespace clutterest
