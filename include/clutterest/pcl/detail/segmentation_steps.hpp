#pragma once
// The image-side steps of the PCL depth segmenter (pcl/segmentation.hpp): the organised cloud
// from a depth image, the crop to the objects, the cleanup that gives left-over object pixels
// (edges without a normal, regions below the minimum size) to a touching segment, and the patch
// graph that pcl::LCCPSegmentation merges. PCL adapter: link clutterest::pcl.

#include <pcl/filters/fast_bilateral.h>
#include <pcl/filters/median_filter.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/supervoxel_clustering.h>
// Compiled here with our flags (see pcl/segmentation.hpp).
#include <pcl/filters/impl/fast_bilateral.hpp>
#include <pcl/filters/impl/median_filter.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include "clutterest/core/image.hpp"
#include "clutterest/sensing/camera.hpp"

namespace clutterest::pcl_detail {

/// Camera-frame organised cloud of `depth` (width x height); NaN where the depth is not in
/// (min_depth, max_depth] or not finite.
inline ::pcl::PointCloud<::pcl::PointXYZ>::Ptr organised_cloud(const DepthImage& depth, const Camera& camera,
                                                               float min_depth, float max_depth) {
  auto cloud = std::make_shared<::pcl::PointCloud<::pcl::PointXYZ>>(static_cast<std::uint32_t>(depth.width),
                                                                    static_cast<std::uint32_t>(depth.height));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  bool dense = true;
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const float d = depth(u, v);
      ::pcl::PointXYZ& p =
          cloud->at(static_cast<std::size_t>(v) * static_cast<std::size_t>(depth.width) + static_cast<std::size_t>(u));
      if (std::isfinite(d) && d > min_depth && d <= max_depth) {
        const Vec3 q = camera.unproject(static_cast<float>(u), static_cast<float>(v), d);
        p = ::pcl::PointXYZ(q.x(), q.y(), q.z());
      } else {
        p = ::pcl::PointXYZ(nan, nan, nan);
        dense = false;
      }
    }
  }
  cloud->is_dense = dense;
  return cloud;
}

/// Labels in `labels` (0 = none) flow into the pixels with `open` set, breadth first over the 8
/// neighbours, across pixel pairs whose points are closer than `max_step` metres. Ties (a pixel
/// reached by two segments in the same round) go to the segment that reached it first in scan
/// order, so the result is deterministic.
inline void grow_into(std::vector<std::uint32_t>& labels, const std::vector<std::uint8_t>& open,
                      const ::pcl::PointCloud<::pcl::PointXYZ>& cloud, float max_step) {
  const int w = static_cast<int>(cloud.width);
  const int h = static_cast<int>(cloud.height);
  const float max_sq = max_step * max_step;
  std::deque<int> queue;
  for (int i = 0; i < w * h; ++i) {
    if (labels[static_cast<std::size_t>(i)] != 0) queue.push_back(i);
  }
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop_front();
    const int u = i % w;
    const int v = i / w;
    const ::pcl::PointXYZ& p = cloud[static_cast<std::size_t>(i)];
    for (int dv = -1; dv <= 1; ++dv) {
      for (int du = -1; du <= 1; ++du) {
        const int uu = u + du;
        const int vv = v + dv;
        if ((du == 0 && dv == 0) || uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
        const auto j = static_cast<std::size_t>(vv * w + uu);
        if (!open[j] || labels[j] != 0) continue;
        const ::pcl::PointXYZ& q = cloud[j];
        const float dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
        if (!(dx * dx + dy * dy + dz * dz < max_sq)) continue;
        labels[j] = labels[static_cast<std::size_t>(i)];
        queue.push_back(static_cast<int>(j));
      }
    }
  }
}

/// Pixel count of every label (index = label).
inline std::vector<std::size_t> label_sizes(const std::vector<std::uint32_t>& labels, std::uint32_t num_labels) {
  std::vector<std::size_t> n(static_cast<std::size_t>(num_labels) + 1, 0);
  for (const std::uint32_t l : labels) ++n[l];
  return n;
}

/// Segments below `min_pixels` give their pixels back (label 0); returns how many were removed.
inline int drop_small(std::vector<std::uint32_t>& labels, std::uint32_t num_labels, std::size_t min_pixels) {
  const std::vector<std::size_t> n = label_sizes(labels, num_labels);
  int dropped = 0;
  for (std::size_t l = 1; l < n.size(); ++l) dropped += (n[l] > 0 && n[l] < min_pixels) ? 1 : 0;
  for (std::uint32_t& l : labels) {
    if (l != 0 && n[l] < min_pixels) l = 0;
  }
  return dropped;
}

/// The depth of an organised cloud smoothed by PCL's organised filters: pcl::MedianFilter
/// (`median_window` px, 0 = off; no point moves more than `median_max_move` m), then
/// pcl::FastBilateralFilter (`sigma_s` px, 0 = off; range sigma `sigma_r` m). The filters change z
/// only; x and y are scaled with it, so every point stays on its pixel's ray. Missing points stay
/// missing (the bilateral filter gives them a depth of its own, which is dropped).
inline ::pcl::PointCloud<::pcl::PointXYZ>::Ptr smooth_depth(const ::pcl::PointCloud<::pcl::PointXYZ>::Ptr& cloud,
                                                            int median_window, float median_max_move, float sigma_s,
                                                            float sigma_r) {
  auto out = std::make_shared<::pcl::PointCloud<::pcl::PointXYZ>>(*cloud);
  if (median_window >= 2) {
    ::pcl::MedianFilter<::pcl::PointXYZ> median;
    median.setWindowSize(median_window);
    median.setMaxAllowedMovement(median_max_move);
    median.setInputCloud(cloud);
    median.filter(*out);
  }
  if (sigma_s > 0) {
    ::pcl::FastBilateralFilter<::pcl::PointXYZ> bilateral;
    bilateral.setSigmaS(sigma_s);
    bilateral.setSigmaR(sigma_r);
    bilateral.setInputCloud(std::make_shared<::pcl::PointCloud<::pcl::PointXYZ>>(*out));
    bilateral.filter(*out);
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < out->size(); ++i) {
    const ::pcl::PointXYZ& p = (*cloud)[i];
    ::pcl::PointXYZ& q = (*out)[i];
    if (!std::isfinite(p.z) || !std::isfinite(q.z) || !(q.z > 0)) {
      q = ::pcl::PointXYZ(nan, nan, nan);
      continue;
    }
    const float scale = q.z / p.z;
    q.x = p.x * scale, q.y = p.y * scale;
  }
  out->is_dense = false;
  return out;
}

/// The w x h window of `cloud` at (u0, v0), organised.
inline ::pcl::PointCloud<::pcl::PointXYZ>::Ptr crop(const ::pcl::PointCloud<::pcl::PointXYZ>& cloud, int u0, int v0,
                                                    int w, int h) {
  auto out = std::make_shared<::pcl::PointCloud<::pcl::PointXYZ>>(static_cast<std::uint32_t>(w),
                                                                  static_cast<std::uint32_t>(h));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      (*out)[static_cast<std::size_t>(v * w + u)] =
          cloud[static_cast<std::size_t>(v0 + v) * cloud.width + static_cast<std::size_t>(u0 + u)];
    }
  }
  out->is_dense = false;
  return out;
}

/// Patches (labels 1..n) that touch: 8-neighbour pixel pairs closer than `max_step` metres, at
/// least `min_contact` of them. Both directions, as pcl::SupervoxelClustering gives them.
inline std::multimap<std::uint32_t, std::uint32_t> patch_adjacency(const std::vector<std::uint32_t>& labels,
                                                                   const ::pcl::PointCloud<::pcl::PointXYZ>& cloud,
                                                                   float max_step, int min_contact) {
  const int w = static_cast<int>(cloud.width);
  const int h = static_cast<int>(cloud.height);
  const float max_sq = max_step * max_step;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> contact;
  const int du[4] = {1, -1, 0, 1};
  const int dv[4] = {0, 1, 1, 1};
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const auto i = static_cast<std::size_t>(v * w + u);
      const std::uint32_t a = labels[i];
      if (a == 0) continue;
      for (int k = 0; k < 4; ++k) {
        const int uu = u + du[k], vv = v + dv[k];
        if (uu < 0 || uu >= w || vv >= h) continue;
        const auto j = static_cast<std::size_t>(vv * w + uu);
        const std::uint32_t b = labels[j];
        if (b == 0 || b == a) continue;
        const ::pcl::PointXYZ& p = cloud[i];
        const ::pcl::PointXYZ& q = cloud[j];
        const float dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
        if (dx * dx + dy * dy + dz * dz < max_sq) ++contact[{std::min(a, b), std::max(a, b)}];
      }
    }
  }
  std::multimap<std::uint32_t, std::uint32_t> out;
  for (const auto& [pair, n] : contact) {
    if (n < min_contact) continue;
    out.emplace(pair.first, pair.second);
    out.emplace(pair.second, pair.first);
  }
  return out;
}

/// One pcl::Supervoxel per patch for pcl::LCCPSegmentation: the centroid of its points and the
/// mean of its finite normals (patches without one are left out).
inline std::map<std::uint32_t, ::pcl::Supervoxel<::pcl::PointXYZ>::Ptr> patch_supervoxels(
    const std::vector<std::uint32_t>& labels, const ::pcl::PointCloud<::pcl::PointXYZ>& cloud,
    const ::pcl::PointCloud<::pcl::Normal>& normals, std::uint32_t num_labels) {
  std::vector<Eigen::Vector3d> sum_p(num_labels + 1, Eigen::Vector3d::Zero()),
      sum_n(num_labels + 1, Eigen::Vector3d::Zero());
  std::vector<int> count(num_labels + 1, 0);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::uint32_t l = labels[i];
    if (l == 0) continue;
    sum_p[l] += cloud[i].getVector3fMap().cast<double>();
    ++count[l];
    const ::pcl::Normal& n = normals[i];
    if (std::isfinite(n.normal_x)) sum_n[l] += n.getNormalVector3fMap().cast<double>();
  }
  std::map<std::uint32_t, ::pcl::Supervoxel<::pcl::PointXYZ>::Ptr> out;
  for (std::uint32_t l = 1; l <= num_labels; ++l) {
    if (count[l] == 0 || !(sum_n[l].norm() > 0)) continue;
    auto sv = std::make_shared<::pcl::Supervoxel<::pcl::PointXYZ>>();
    const Eigen::Vector3f c = (sum_p[l] / count[l]).cast<float>();
    const Eigen::Vector3f n = sum_n[l].normalized().cast<float>();
    sv->centroid_.x = c.x();
    sv->centroid_.y = c.y();
    sv->centroid_.z = c.z();
    sv->normal_.normal_x = n.x();
    sv->normal_.normal_y = n.y();
    sv->normal_.normal_z = n.z();
    out.emplace(l, sv);
  }
  return out;
}

}  // namespace clutterest::pcl_detail
