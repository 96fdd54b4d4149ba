#pragma once
// Intervals for the experiment tables (docs/reproduction.md, "How a run is scored"): a percentile
// bootstrap over scenes of a pooled per-object mean, and of a paired difference between two
// methods run on the same scenes, and of a least-squares slope (the dose-response of
// docs/reproduction.md). Seeded: the same input gives the same interval.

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
inline Interval bootstrap_pooled_mean(const std::vector<SceneSum>& scenes, std::uint64_t seed, int resamples = 2000,
                                      double level = 0.95) {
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

/// Ordinary least-squares line y = intercept + slope * x (NaN when x has no spread).
struct LinearFit {
  double slope = std::numeric_limits<double>::quiet_NaN();
  double intercept = std::numeric_limits<double>::quiet_NaN();
};

namespace detail {
inline LinearFit least_squares(const std::vector<double>& x, const std::vector<double>& y,
                               const std::vector<std::size_t>* pick) {
  const std::size_t m = pick ? pick->size() : x.size();
  LinearFit f;
  if (m < 2) return f;
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t j = pick ? (*pick)[i] : i;
    mx += x[j], my += y[j];
  }
  mx /= static_cast<double>(m), my /= static_cast<double>(m);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t j = pick ? (*pick)[i] : i;
    sxx += (x[j] - mx) * (x[j] - mx);
    sxy += (x[j] - mx) * (y[j] - my);
  }
  if (!(sxx > 1e-12 * static_cast<double>(m) * (1.0 + mx * mx))) return f;
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  return f;
}
}  // namespace detail

/// The least-squares line through (x[i], y[i]). Throws when the sizes differ or a value is not finite.
inline LinearFit least_squares_line(const std::vector<double>& x, const std::vector<double>& y) {
  CLUTTEREST_CHECK(x.size() == y.size(), "least_squares_line: x and y need the same length");
  for (std::size_t i = 0; i < x.size(); ++i)
    CLUTTEREST_CHECK(std::isfinite(x[i]) && std::isfinite(y[i]),
                     "least_squares_line: point " + std::to_string(i) + " is not finite");
  return detail::least_squares(x, y, nullptr);
}

/// The least-squares slope of y on x (Interval::mean) and its `level` percentile-bootstrap
/// interval: the points are resampled with replacement within each stratum (`strata[i]`, the
/// design's levels; empty: one stratum), so every draw keeps the design's counts per level.
/// Draws whose x has no spread are left out.
inline Interval bootstrap_slope(const std::vector<double>& x, const std::vector<double>& y,
                                const std::vector<int>& strata, std::uint64_t seed, int resamples = 2000,
                                double level = 0.95) {
  CLUTTEREST_CHECK(strata.empty() || strata.size() == x.size(), "bootstrap_slope: one stratum per point, or none");
  CLUTTEREST_CHECK(resamples >= 1, "bootstrap_slope: resamples must be >= 1");
  CLUTTEREST_CHECK(level > 0.0 && level < 1.0, "bootstrap_slope: level must be in (0, 1)");
  Interval r;
  r.mean = least_squares_line(x, y).slope;
  if (!std::isfinite(r.mean)) return r;
  std::vector<std::vector<std::size_t>> groups;  // point indices per stratum, in first-seen order
  std::vector<int> ids;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const int id = strata.empty() ? 0 : strata[i];
    const auto it = std::find(ids.begin(), ids.end(), id);
    if (it == ids.end()) {
      ids.push_back(id);
      groups.push_back({i});
    } else {
      groups[static_cast<std::size_t>(it - ids.begin())].push_back(i);
    }
  }
  Rng rng(seed);
  std::vector<double> draws(static_cast<std::size_t>(resamples));
  std::vector<std::size_t> pick;
  pick.reserve(x.size());
  for (double& d : draws) {
    pick.clear();
    for (const auto& g : groups)
      for (std::size_t k = 0; k < g.size(); ++k) pick.push_back(g[rng.below(g.size())]);
    d = detail::least_squares(x, y, &pick).slope;
  }
  r.lo = detail::percentile(draws, 0.5 * (1.0 - level));
  r.hi = detail::percentile(draws, 1.0 - 0.5 * (1.0 - level));
  return r;
}

}  // namespace clutterest
