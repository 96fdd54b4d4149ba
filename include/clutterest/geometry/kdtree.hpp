#pragma once
// A kd-tree over a 3D cloud: nearest neighbour, k nearest, radius search. A thin owner of
// nanoflann's KDTreeSingleIndexAdaptor (header-only); distances are Euclidean, in metres.
// Queries are const and thread-safe; the tree owns a copy of its points.

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/parallel.hpp"
#include "clutterest/core/types.hpp"

namespace clutterest {

/// One neighbour of a query: the column index in the tree's cloud and the squared distance.
struct Neighbor {
  Eigen::Index index = -1;                                          ///< column in points()
  float squared_distance = std::numeric_limits<float>::infinity();  ///< m^2
  float distance() const { return std::sqrt(squared_distance); }    ///< m
};

namespace detail {

#if NANOFLANN_VERSION >= 0x150
using NanoflannSearchParams = nanoflann::SearchParameters;  // renamed in nanoflann 1.5
#else
using NanoflannSearchParams = nanoflann::SearchParams;
#endif

// nanoflann's dataset adaptor over a column-major 3 x N float matrix.
struct CloudAdaptor {
  const float* data = nullptr;
  std::size_t size = 0;
  std::size_t kdtree_get_point_count() const { return size; }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return data[3 * i + dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

// nanoflann result set keeping the single nearest point.
struct NearestResultSet {
  std::uint32_t index = 0;
  float squared_distance = std::numeric_limits<float>::infinity();
  bool found = false;
  std::size_t size() const { return found ? 1 : 0; }
  bool full() const { return found; }
  bool addPoint(float d, std::uint32_t i) {
    if (d < squared_distance) {
      squared_distance = d;
      index = i;
      found = true;
    }
    return true;
  }
  float worstDist() const { return squared_distance; }
};

// nanoflann result set collecting every point with squared distance <= r2 (inclusive: nanoflann
// only offers points strictly below worstDist(), so that is the next float above r2).
struct RadiusResultSet {
  float r2 = 0.0f;
  float bound = 0.0f;
  std::vector<Neighbor>* out = nullptr;
  std::size_t size() const { return out->size(); }
  bool full() const { return true; }
  bool addPoint(float d, std::uint32_t i) {
    if (d <= r2) out->push_back({static_cast<Eigen::Index>(i), d});
    return true;
  }
  float worstDist() const { return bound; }
};

}  // namespace detail

struct KdTreeSettings {
  int leaf_size = 16;  ///< points per leaf; 10-20 is the usual sweet spot
};

class KdTree {
 public:
  using Settings = KdTreeSettings;

  /// Builds the tree over `points` (copied, or moved in). Throws on an empty or non-finite
  /// cloud or a non-positive leaf size.
  explicit KdTree(Cloud points, const Settings& settings = Settings());

  KdTree(KdTree&&) noexcept = default;
  KdTree& operator=(KdTree&&) noexcept = default;
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  // A moved-from KdTree may only be destroyed or assigned to.

  /// The indexed cloud (3 x N, metres).
  const Cloud& points() const { return impl_->points; }
  Eigen::Index size() const { return impl_->points.cols(); }

  /// The nearest point to `query` (which must be finite). Ties go to any of the tied points.
  Neighbor nearest(const Vec3& query) const {
    detail::NearestResultSet result;
    impl_->index.findNeighbors(result, query.data(), detail::NanoflannSearchParams());
    return {static_cast<Eigen::Index>(result.index), result.squared_distance};
  }

  /// The min(k, size()) nearest points to `query`, nearest first.
  std::vector<Neighbor> knn(const Vec3& query, int k) const {
    CLUTTEREST_CHECK(k > 0, "KdTree::knn: k must be > 0, got " + std::to_string(k));
    const std::size_t kk = std::min<std::size_t>(static_cast<std::size_t>(k), static_cast<std::size_t>(size()));
    std::vector<std::uint32_t> idx(kk);
    std::vector<float> d2(kk);
    nanoflann::KNNResultSet<float, std::uint32_t> result(kk);
    result.init(idx.data(), d2.data());
    impl_->index.findNeighbors(result, query.data(), detail::NanoflannSearchParams());
    std::vector<Neighbor> out(result.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i] = {static_cast<Eigen::Index>(idx[i]), d2[i]};
    }
    return out;
  }

  /// Every point within distance `radius` of `query` (inclusive), nearest first when `sorted`,
  /// otherwise in tree order.
  std::vector<Neighbor> radius_search(const Vec3& query, float radius, bool sorted = true) const {
    std::vector<Neighbor> out;
    radius_search(query, radius, out, sorted);
    return out;
  }

  /// As above, into `out` (cleared first; reuse it to avoid allocations in loops).
  void radius_search(const Vec3& query, float radius, std::vector<Neighbor>& out, bool sorted = true) const {
    CLUTTEREST_CHECK(std::isfinite(radius) && radius >= 0.0f, "KdTree::radius_search: radius must be finite and >= 0");
    out.clear();
    detail::RadiusResultSet result;
    result.r2 = radius * radius;
    result.bound = std::nextafter(result.r2, std::numeric_limits<float>::infinity());
    result.out = &out;
    impl_->index.findNeighbors(result, query.data(), detail::NanoflannSearchParams());
    if (sorted) {
      std::sort(out.begin(), out.end(), [](const Neighbor& x, const Neighbor& y) {
        return x.squared_distance < y.squared_distance ||
               (x.squared_distance == y.squared_distance && x.index < y.index);
      });
    }
  }

  /// The nearest point of the tree to every column of `queries` (finite; checked), computed on
  /// `threads` threads (0 = all cores); the result does not depend on the thread count.
  std::vector<Neighbor> nearest_neighbors(const Cloud& queries, int threads = 1) const {
    CLUTTEREST_CHECK(queries.allFinite(), "KdTree::nearest_neighbors: queries contain NaN or infinite coordinates");
    std::vector<Neighbor> out(static_cast<std::size_t>(queries.cols()));
    const std::size_t chunk = 4096;
    const std::size_t n = out.size();
    parallel_for((n + chunk - 1) / chunk, threads, [&](std::size_t c) {
      const std::size_t end = std::min(n, (c + 1) * chunk);
      for (std::size_t i = c * chunk; i < end; ++i) {
        out[i] = nearest(queries.col(static_cast<Eigen::Index>(i)));
      }
    });
    return out;
  }

 private:
  using Index = nanoflann::KDTreeSingleIndexAdaptor<
      nanoflann::L2_Simple_Adaptor<float, detail::CloudAdaptor, float, std::uint32_t>, detail::CloudAdaptor, 3,
      std::uint32_t>;

  // Heap-allocated so that the index's reference to the adaptor (and the adaptor's pointer to
  // the points) survive moves of the KdTree.
  struct Impl {
    Cloud points;
    detail::CloudAdaptor adaptor;
    Index index;
    Impl(Cloud p, const Settings& s)
        : points(std::move(p)),
          adaptor{points.data(), static_cast<std::size_t>(points.cols())},
          index(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<std::size_t>(s.leaf_size))) {}
  };
  std::unique_ptr<Impl> impl_;
};

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE KdTree::KdTree(Cloud points, const Settings& settings) {
  check_cloud(points, "KdTree: points");
  CLUTTEREST_CHECK(settings.leaf_size > 0, "KdTree: leaf_size must be > 0, got " + std::to_string(settings.leaf_size));
  CLUTTEREST_CHECK(points.cols() < std::numeric_limits<std::uint32_t>::max(),
                   "KdTree: too many points (" + std::to_string(points.cols()) + ")");
  impl_ = std::make_unique<Impl>(std::move(points), settings);
}
#endif

}  // namespace clutterest
