#pragma once
// Cloud <-> pcl::PointCloud<pcl::PointXYZ>. PCL adapter: link clutterest::pcl.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>

#include "clutterest/core/types.hpp"

namespace clutterest {

/// A new PCL cloud with the points of `cloud` (unorganised: width = N, height = 1).
inline ::pcl::PointCloud<::pcl::PointXYZ>::Ptr to_pcl(const Cloud& cloud) {
  auto out = std::make_shared<::pcl::PointCloud<::pcl::PointXYZ>>();
  out->resize(static_cast<std::size_t>(cloud.cols()));
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
    (*out)[static_cast<std::size_t>(i)] = ::pcl::PointXYZ(cloud(0, i), cloud(1, i), cloud(2, i));
  }
  out->width = static_cast<std::uint32_t>(cloud.cols());
  out->height = 1;
  out->is_dense = cloud.allFinite();
  return out;
}

/// The points of a PCL cloud, row by row. With `skip_non_finite`, points with a NaN or infinite
/// coordinate (PCL's "invalid" points of organised clouds) are left out; otherwise kept as is.
inline Cloud from_pcl(const ::pcl::PointCloud<::pcl::PointXYZ>& cloud, bool skip_non_finite = false) {
  Cloud out(3, static_cast<Eigen::Index>(cloud.size()));
  Eigen::Index n = 0;
  for (const ::pcl::PointXYZ& p : cloud) {
    if (skip_non_finite && !(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) {
      continue;
    }
    out.col(n++) = Vec3(p.x, p.y, p.z);
  }
  out.conservativeResize(3, n);
  return out;
}

}  // namespace clutterest
