#pragma once
// Deterministic voxel-grid filters for accumulated clouds (docs/memory.md).
//
// A voxel of size v holds the points p with floor(p / v) = key (per axis, in the cloud's own
// frame). Every filter returns one point per occupied voxel, in ascending key order (keys compare
// lexicographically as (x, y, z)), so the output does not depend on the input order:
//   point  = the weighted centroid of the voxel's points (double accumulation);
//   weight = the sum of their weights (how many raw points the voxel stands for);
//   views  = how many observations saw the voxel (see voxel_merge).
// Coordinates must satisfy |p / v| < 2^20 (3 km at v = 3 mm); larger ones are rejected.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/core/types.hpp"

namespace clutterest {

/// A cloud whose points stand for several raw points (weights) seen in several views.
struct WeightedCloud {
  Cloud points = Cloud(3, 0);        ///< 3 x N
  Scalars weights = Scalars(0);      ///< N, > 0: raw points merged into each point
  std::vector<std::uint16_t> views;  ///< N: observations that saw each point's voxel (0: adds no view)

  Eigen::Index size() const { return points.cols(); }

  /// Raw points of one view: weight 1, views 1.
  static WeightedCloud from_view(const Cloud& cloud) {
    WeightedCloud w;
    w.points = cloud;
    w.weights = Scalars::Ones(cloud.cols());
    w.views.assign(static_cast<std::size_t>(cloud.cols()), std::uint16_t{1});
    return w;
  }

  void validate(const std::string& name) const {
    CLUTTEREST_CHECK(weights.size() == points.cols() && views.size() == static_cast<std::size_t>(points.cols()),
                     name + ": " + std::to_string(points.cols()) + " points but " + std::to_string(weights.size()) +
                         " weights and " + std::to_string(views.size()) + " view counts");
    CLUTTEREST_CHECK(points.allFinite() && weights.allFinite() && (weights.array() > 0.0f).all(),
                     name + ": points must be finite and weights positive");
  }
};

namespace detail {

inline constexpr std::int64_t kVoxelKeyHalf = std::int64_t{1} << 20;

inline std::uint64_t voxel_key(const Vec3& p, double inv_voxel) {
  std::uint64_t key = 0;
  for (int k = 0; k < 3; ++k) {
    const double c = std::floor(static_cast<double>(p[k]) * inv_voxel);
    CLUTTEREST_CHECK(
        std::abs(c) < static_cast<double>(kVoxelKeyHalf),
        "voxel filter: coordinate " + std::to_string(p[k]) + " is too far from the origin for this voxel size");
    key = (key << 21) | static_cast<std::uint64_t>(static_cast<std::int64_t>(c) + kVoxelKeyHalf);
  }
  return key;
}

inline void check_voxel(float voxel, const char* who) {
  CLUTTEREST_CHECK(voxel > 0.0f && std::isfinite(voxel),
                   std::string(who) + ": voxel size must be positive and finite, got " + std::to_string(voxel));
}

/// (key, source, index) sorted: source 0 = first cloud, 1 = second.
struct KeyedPoint {
  std::uint64_t key;
  std::uint32_t source;
  std::uint32_t index;
  bool operator<(const KeyedPoint& o) const {
    if (key != o.key) return key < o.key;
    if (source != o.source) return source < o.source;
    return index < o.index;
  }
};

}  // namespace detail

/// Voxel filter of two weighted clouds in the same frame (b may be empty). Per voxel: weighted
/// centroid, summed weights, and views = (max views of a's points in it) + (max views of b's
/// points in it): views add across the two inputs and take the maximum within each. Merging an
/// accumulated model (a) with a new view (b, views 1) so counts the new view once per voxel.
inline WeightedCloud voxel_merge(const WeightedCloud& a, const WeightedCloud& b, float voxel) {
  detail::check_voxel(voxel, "voxel_merge");
  a.validate("voxel_merge: first cloud");
  b.validate("voxel_merge: second cloud");
  const double inv = 1.0 / static_cast<double>(voxel);
  std::vector<detail::KeyedPoint> keyed;
  keyed.reserve(static_cast<std::size_t>(a.size() + b.size()));
  const WeightedCloud* src[2] = {&a, &b};
  for (std::uint32_t s = 0; s < 2; ++s) {
    for (Eigen::Index i = 0; i < src[s]->size(); ++i) {
      keyed.push_back({detail::voxel_key(src[s]->points.col(i), inv), s, static_cast<std::uint32_t>(i)});
    }
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<Eigen::Vector3d> sum;
  std::vector<double> weight;
  std::vector<std::uint16_t> views;
  for (std::size_t j = 0; j < keyed.size();) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    double w = 0.0;
    std::uint32_t max_views[2] = {0, 0};
    std::size_t k = j;
    for (; k < keyed.size() && keyed[k].key == keyed[j].key; ++k) {
      const WeightedCloud& c = *src[keyed[k].source];
      const Eigen::Index i = keyed[k].index;
      const double wi = static_cast<double>(c.weights[i]);
      s += wi * c.points.col(i).cast<double>();
      w += wi;
      max_views[keyed[k].source] =
          std::max<std::uint32_t>(max_views[keyed[k].source], c.views[static_cast<std::size_t>(i)]);
    }
    sum.push_back(s / w);
    weight.push_back(w);
    views.push_back(static_cast<std::uint16_t>(std::min<std::uint32_t>(max_views[0] + max_views[1], 65535u)));
    j = k;
  }
  WeightedCloud out;
  out.points.resize(3, static_cast<Eigen::Index>(sum.size()));
  out.weights.resize(static_cast<Eigen::Index>(sum.size()));
  for (std::size_t i = 0; i < sum.size(); ++i) {
    out.points.col(static_cast<Eigen::Index>(i)) = sum[i].cast<float>();
    out.weights[static_cast<Eigen::Index>(i)] = static_cast<float>(weight[i]);
  }
  out.views = std::move(views);
  return out;
}

/// Voxel filter of one weighted cloud (views: the maximum within each voxel).
inline WeightedCloud voxel_filter(const WeightedCloud& cloud, float voxel) {
  return voxel_merge(cloud, WeightedCloud{}, voxel);
}

/// Plain voxel downsampling: one centroid per occupied voxel, ascending key order.
inline Cloud voxel_downsample(const Cloud& cloud, float voxel) {
  CLUTTEREST_CHECK(cloud.allFinite(), "voxel_downsample: cloud contains NaN or infinite coordinates");
  return voxel_filter(WeightedCloud::from_view(cloud), voxel).points;
}

struct BoundedVoxelSettings {
  float voxel = 0.003f;            ///< metres
  Eigen::Index max_points = 4096;  ///< at most this many points are kept
  float growth = 1.25f;            ///< voxel growth per coarsening round (> 1)

  void validate() const {
    detail::check_voxel(voxel, "BoundedVoxelSettings");
    CLUTTEREST_CHECK(max_points >= 1, "BoundedVoxelSettings: max_points must be >= 1");
    CLUTTEREST_CHECK(growth > 1.0f && std::isfinite(growth),
                     "BoundedVoxelSettings: growth must be > 1, got " + std::to_string(growth));
  }
};

struct BoundedVoxelResult {
  WeightedCloud cloud;
  float voxel = 0.0f;  ///< voxel size actually used (settings.voxel * growth^rounds)
  int rounds = 0;      ///< coarsening rounds needed to fit max_points
};

/// voxel_merge(a, b, voxel); while more than max_points remain, the result is filtered again
/// with the voxel grown by `growth` (views: maximum within a voxel). The bound keeps the
/// spatial coverage (every region keeps a point) and gives up resolution instead.
inline BoundedVoxelResult bounded_voxel_merge(const WeightedCloud& a, const WeightedCloud& b,
                                              const BoundedVoxelSettings& s) {
  s.validate();
  BoundedVoxelResult r;
  r.voxel = s.voxel;
  r.cloud = voxel_merge(a, b, s.voxel);
  while (r.cloud.size() > s.max_points) {
    r.voxel *= s.growth;
    ++r.rounds;
    r.cloud = voxel_filter(r.cloud, r.voxel);
  }
  return r;
}

/// Indices of `n` columns of `cloud` spread over its voxels: one point of each occupied voxel
/// (of size `voxel`, a uniform draw among the voxels) first, then, when there are fewer voxels than n,
/// the other points in the same order. Where points crowd (a refinement that keeps every iterate
/// piles points onto a few maxima) it keeps coverage that a uniform draw would give to the crowd.
/// Returns every index (permuted) when n >= cloud.cols(). Same seed, same indices.
inline std::vector<Eigen::Index> stratified_subsample(const Cloud& cloud, Eigen::Index n, float voxel,
                                                      std::uint64_t seed) {
  detail::check_voxel(voxel, "stratified_subsample");
  CLUTTEREST_CHECK(n >= 0, "stratified_subsample: n must be >= 0, got " + std::to_string(n));
  CLUTTEREST_CHECK(cloud.allFinite(), "stratified_subsample: cloud contains NaN or infinite coordinates");
  const Eigen::Index m = cloud.cols();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(m));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  Rng rng(seed);
  for (Eigen::Index i = m - 1; i > 0; --i)  // Fisher-Yates
    std::swap(order[static_cast<std::size_t>(i)],
              order[static_cast<std::size_t>(rng.below(static_cast<std::uint64_t>(i + 1)))]);
  const double inv = 1.0 / static_cast<double>(voxel);
  std::unordered_set<std::uint64_t> seen;
  std::vector<Eigen::Index> first, rest;
  for (const Eigen::Index i : order)
    (seen.insert(detail::voxel_key(cloud.col(i), inv)).second ? first : rest).push_back(i);
  // A voxel's first point in `order` is a uniform pick within it; the voxels themselves are
  // drawn again so that a crowded voxel is not more likely to be kept.
  for (std::size_t i = first.size(); i > 1; --i) std::swap(first[i - 1], first[rng.below(i)]);
  first.insert(first.end(), rest.begin(), rest.end());
  first.resize(static_cast<std::size_t>(std::min(m, n)));
  return first;
}

}  // namespace clutterest
