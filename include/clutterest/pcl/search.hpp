#pragma once
// PCL search through clutterest's kd-tree (geometry/kdtree.hpp, nanoflann): a
// pcl::search::KdTree<PointXYZ> that PCL's registration objects accept through
// setSearchMethodTarget / setSearchMethodSource.
// PCL adapter: link clutterest::pcl.
//
// Why: Debian's PCL builds FLANN with OpenMP, and every single-point nearestKSearch of
// pcl::KdTreeFLANN opens an OpenMP parallel region. GICP queries k neighbours for every point of
// both clouds at every align(); from worker threads those regions cost more in futex calls than
// the search itself (perf: ~50 % of a memory episode). Results are exact in both trees; ties
// between equidistant points may be broken differently.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <memory>
#include <optional>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/geometry/kdtree.hpp"

namespace clutterest {

class PclNanoflannSearch : public ::pcl::search::KdTree<::pcl::PointXYZ> {
 public:
  using Point = ::pcl::PointXYZ;
  using Base = ::pcl::search::KdTree<Point>;
  using Ptr = std::shared_ptr<PclNanoflannSearch>;
  using Base::nearestKSearch;
  using Base::radiusSearch;

  PclNanoflannSearch() : Base(true) {}

  /// Indexes `cloud` (or its `indices`); every point must be finite.
  void setInputCloud(const PointCloudConstPtr& cloud, const IndicesConstPtr& indices = IndicesConstPtr()) override {
    CLUTTEREST_CHECK(cloud != nullptr, "PclNanoflannSearch: null cloud");
    input_ = cloud;
    indices_ = indices;
    const bool sub = indices != nullptr && !indices->empty();
    const std::size_t n = sub ? indices->size() : cloud->size();
    CLUTTEREST_CHECK(n > 0, "PclNanoflannSearch: empty cloud");
    Cloud pts(3, static_cast<Eigen::Index>(n));
    map_.clear();
    if (sub) map_.assign(indices->begin(), indices->end());
    for (std::size_t i = 0; i < n; ++i) {
      const Point& p = (*cloud)[sub ? static_cast<std::size_t>(map_[i]) : i];
      pts.col(static_cast<Eigen::Index>(i)) = Vec3(p.x, p.y, p.z);
    }
    tree_.emplace(std::move(pts));
  }

  int nearestKSearch(const Point& point, int k, ::pcl::Indices& k_indices,
                     std::vector<float>& k_sqr_distances) const override {
    CLUTTEREST_CHECK(tree_.has_value(), "PclNanoflannSearch: nearestKSearch before setInputCloud");
    k_indices.clear();
    k_sqr_distances.clear();
    if (k <= 0) return 0;
    if (k == 1) {  // correspondence search (ICP, GICP): no allocation per query
      const Neighbor nb = tree_->nearest(Vec3(point.x, point.y, point.z));
      k_indices.push_back(original(nb.index));
      k_sqr_distances.push_back(nb.squared_distance);
      return 1;
    }
    for (const Neighbor& nb : tree_->knn(Vec3(point.x, point.y, point.z), k)) {
      k_indices.push_back(original(nb.index));
      k_sqr_distances.push_back(nb.squared_distance);
    }
    return static_cast<int>(k_indices.size());
  }

  int radiusSearch(const Point& point, double radius, ::pcl::Indices& k_indices, std::vector<float>& k_sqr_distances,
                   unsigned int max_nn = 0) const override {
    CLUTTEREST_CHECK(tree_.has_value(), "PclNanoflannSearch: radiusSearch before setInputCloud");
    k_indices.clear();
    k_sqr_distances.clear();
    for (const Neighbor& nb : tree_->radius_search(Vec3(point.x, point.y, point.z), static_cast<float>(radius), true)) {
      if (max_nn > 0 && k_indices.size() >= max_nn) break;
      k_indices.push_back(original(nb.index));
      k_sqr_distances.push_back(nb.squared_distance);
    }
    return static_cast<int>(k_indices.size());
  }

 private:
  std::optional<::clutterest::KdTree> tree_;
  std::vector<::pcl::index_t> map_;  // tree column -> cloud index (when indices were given)

  ::pcl::index_t original(Eigen::Index i) const {
    return map_.empty() ? static_cast<::pcl::index_t>(i) : map_[static_cast<std::size_t>(i)];
  }
};

}  // namespace clutterest
