#pragma once
// Symmetric Chamfer distance with PCL's kd-tree (pcl::KdTreeFLANN): the same definition, units
// and result struct as geometry/chamfer.hpp (see there), as a cross-check and for PCL users.
// PCL adapter: link clutterest::pcl. Single-threaded.

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <vector>

#include "clutterest/geometry/chamfer.hpp"
#include "clutterest/pcl/conversions.hpp"

namespace clutterest {

namespace detail {
inline DirectedDistance directed_distance_pcl(const ::pcl::PointCloud<::pcl::PointXYZ>& queries,
                                              const std::vector<std::uint32_t>& order,
                                              const ::pcl::KdTreeFLANN<::pcl::PointXYZ>& target) {
  std::vector<int> index(1);
  std::vector<float> d2(1);
  // Same query order and chunked summation as the core version, so both give the same sums.
  return directed_mean(static_cast<Eigen::Index>(queries.size()), 1, [&](Eigen::Index i) {
    target.nearestKSearch(queries[order[static_cast<std::size_t>(i)]], 1, index, d2);
    return static_cast<double>(d2[0]);
  });
}
}  // namespace detail

/// Symmetric Chamfer distance between two PCL clouds (non-empty, every point finite).
inline ChamferResult chamfer_distance_pcl(const ::pcl::PointCloud<::pcl::PointXYZ>::ConstPtr& a,
                                          const ::pcl::PointCloud<::pcl::PointXYZ>::ConstPtr& b) {
  CLUTTEREST_CHECK(a && b, "chamfer_distance_pcl: null cloud");
  const Cloud ca = from_pcl(*a), cb = from_pcl(*b);
  check_cloud(ca, "chamfer_distance_pcl: cloud a");
  check_cloud(cb, "chamfer_distance_pcl: cloud b");
  ::pcl::KdTreeFLANN<::pcl::PointXYZ> tree_a, tree_b;  // exact search (epsilon 0)
  tree_a.setInputCloud(a);
  tree_b.setInputCloud(b);
  return detail::combine_directed(detail::directed_distance_pcl(*a, detail::spatial_order(ca), tree_b),
                                  detail::directed_distance_pcl(*b, detail::spatial_order(cb), tree_a));
}

/// Symmetric Chamfer distance between clouds `a` and `b` through PCL's kd-tree.
inline ChamferResult chamfer_distance_pcl(const Cloud& a, const Cloud& b) {
  check_cloud(a, "chamfer_distance_pcl: cloud a");
  check_cloud(b, "chamfer_distance_pcl: cloud b");
  return chamfer_distance_pcl(to_pcl(a), to_pcl(b));
}

}  // namespace clutterest
