#pragma once
// Symmetric Chamfer distance between two point clouds (the paper's evaluation metric, Sec. IV),
// with nearest neighbours from a kd-tree (geometry/kdtree.hpp).
//
// Definition (both directions are averaged, then the two averages are halved):
//   d_AB = (1/|A|) sum_{a in A} min_{b in B} |a - b|        (metres)
//   d_BA = (1/|B|) sum_{b in B} min_{a in A} |a - b|        (metres)
//   mean          = 0.5 * (d_AB + d_BA)                      (metres)
//   mean_squared  = 0.5 * ((1/|A|) sum_a min_b |a - b|^2
//                        + (1/|B|) sum_b min_a |a - b|^2)    (square metres)
// Some papers report the sum d_AB + d_BA instead (twice `mean`); we never do.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/parallel.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/geometry/kdtree.hpp"

namespace clutterest {

struct ChamferResult {
  double mean = 0.0;          ///< m: 0.5 * (d_AB + d_BA), see the file comment
  double mean_squared = 0.0;  ///< m^2: 0.5 * (mean squared A->B + mean squared B->A)
  double mean_a_to_b = 0.0;   ///< m: d_AB, mean distance from a point of A to its nearest in B
  double mean_b_to_a = 0.0;   ///< m: d_BA
};

/// Mean nearest-neighbour distance (m) and squared distance (m^2) from `queries` to `target`.
struct DirectedDistance {
  double mean = 0.0;
  double mean_squared = 0.0;
};

namespace detail {
/// Sums in fixed chunks, then the chunk sums in order: the result is identical for every thread
/// count (no atomics, no thread-order dependence).
template <class SquaredDistanceOf>
DirectedDistance directed_mean(Eigen::Index n, int threads, const SquaredDistanceOf& d2_of) {
  const std::size_t count = static_cast<std::size_t>(n);
  const std::size_t chunk = 4096;
  const std::size_t chunks = (count + chunk - 1) / chunk;
  std::vector<double> sum(chunks, 0.0), sum_sq(chunks, 0.0);
  parallel_for(chunks, threads, [&](std::size_t c) {
    const std::size_t end = std::min(count, (c + 1) * chunk);
    double s = 0.0, s2 = 0.0;
    for (std::size_t i = c * chunk; i < end; ++i) {
      const double d2 = d2_of(static_cast<Eigen::Index>(i));
      s += std::sqrt(d2);
      s2 += d2;
    }
    sum[c] = s;
    sum_sq[c] = s2;
  });
  DirectedDistance out;
  for (std::size_t c = 0; c < chunks; ++c) {
    out.mean += sum[c];
    out.mean_squared += sum_sq[c];
  }
  out.mean /= static_cast<double>(n);
  out.mean_squared /= static_cast<double>(n);
  return out;
}

inline ChamferResult combine_directed(const DirectedDistance& ab, const DirectedDistance& ba) {
  ChamferResult r;
  r.mean_a_to_b = ab.mean;
  r.mean_b_to_a = ba.mean;
  r.mean = 0.5 * (ab.mean + ba.mean);
  r.mean_squared = 0.5 * (ab.mean_squared + ba.mean_squared);
  return r;
}
}  // namespace detail

namespace detail {
/// The columns of a cloud in Morton (z-curve) order of their cells on a 1024^3 grid over its
/// bounds: consecutive queries then visit the same part of the target tree (about 2x faster
/// than random order on 100k points).
CLUTTEREST_INLINE std::vector<std::uint32_t> spatial_order(const Cloud& cloud)
#if CLUTTEREST_DEFINE
{
  const Vec3 lo = cloud.rowwise().minCoeff();
  const Vec3 extent = cloud.rowwise().maxCoeff() - lo;
  const float scale = 1023.0f / std::max(extent.maxCoeff(), 1e-30f);
  auto spread = [](std::uint64_t x) {  // 10 bits -> every third bit
    x = (x | (x << 16)) & 0x030000FFull;
    x = (x | (x << 8)) & 0x0300F00Full;
    x = (x | (x << 4)) & 0x030C30C3ull;
    x = (x | (x << 2)) & 0x09249249ull;
    return x;
  };
  std::vector<std::uint64_t> keys(static_cast<std::size_t>(cloud.cols()));
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
    std::uint64_t code = 0;
    for (int d = 0; d < 3; ++d) {
      const auto q = static_cast<std::uint64_t>(std::clamp((cloud(d, i) - lo[d]) * scale, 0.0f, 1023.0f));
      code |= spread(q) << d;
    }
    keys[static_cast<std::size_t>(i)] = (code << 32) | static_cast<std::uint64_t>(i);
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint32_t> order(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) order[i] = static_cast<std::uint32_t>(keys[i]);
  return order;
}
#else
    ;
#endif
}  // namespace detail

/// Mean distance from every point of `queries` (non-empty, finite) to its nearest point in
/// `target`, on `threads` threads (0 = all cores; the result does not depend on it).
inline DirectedDistance directed_distance(const Cloud& queries, const KdTree& target, int threads = 1) {
  check_cloud(queries, "directed_distance: queries");
  const std::vector<std::uint32_t> order = detail::spatial_order(queries);
  return detail::directed_mean(queries.cols(), threads, [&](Eigen::Index i) {
    return static_cast<double>(target.nearest(queries.col(order[static_cast<std::size_t>(i)])).squared_distance);
  });
}

/// Distance (m) from every point of `queries` to its nearest point in `target`.
inline Eigen::VectorXf nearest_distances(const Cloud& queries, const KdTree& target, int threads = 1) {
  check_cloud(queries, "nearest_distances: queries");
  Eigen::VectorXf out(queries.cols());
  const std::vector<Neighbor> nn = target.nearest_neighbors(queries, threads);
  for (Eigen::Index i = 0; i < queries.cols(); ++i) out[i] = nn[i].distance();
  return out;
}

/// Symmetric Chamfer distance between the clouds of two kd-trees (see the file comment for the
/// exact definition and units). Build the trees once to compare one cloud with many.
inline ChamferResult chamfer_distance(const KdTree& a, const KdTree& b, int threads = 1) {
  return detail::combine_directed(directed_distance(a.points(), b, threads), directed_distance(b.points(), a, threads));
}

/// Symmetric Chamfer distance between clouds `a` and `b` (non-empty, finite; metres) on
/// `threads` threads (0 = all cores; the result does not depend on it). Builds one kd-tree per
/// cloud.
inline ChamferResult chamfer_distance(const Cloud& a, const Cloud& b, int threads = 1) {
  check_cloud(a, "chamfer_distance: cloud a");
  check_cloud(b, "chamfer_distance: cloud b");
  const KdTree tree_a(a), tree_b(b);
  return chamfer_distance(tree_a, tree_b, threads);
}

}  // namespace clutterest
