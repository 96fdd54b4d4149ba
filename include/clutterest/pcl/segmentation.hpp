#pragma once
// Instance segmentation from a depth image alone, with PCL: a Segmenter (sensing/segmenter.hpp)
// for a real RGB-D camera, where no renderer hands out masks. PCL adapter: link clutterest::pcl.
//
//   1. back-project the depth into an organised camera-frame cloud;
//   2. the table: pcl::SACSegmentation (RANSAC, SACMODEL_PERPENDICULAR_PLANE) on every
//      `plane_stride`-th pixel, the plane's normal within `plane_max_tilt` of the camera axis;
//      its height is not assumed (z = 0 is a simulator's fact, not a camera's);
//   3. object pixels: more than `min_height` above that plane (towards the camera); the crop is
//      their bounding box, its depth smoothed by pcl::MedianFilter, then pcl::FastBilateralFilter
//      (a stereo camera's noise, docs/sensor.md), and the height test redone on the smoothed depth;
//   4. normals: pcl::IntegralImageNormalEstimation on the organised cloud;
//   5. objects: pcl::RegionGrowing over the object points with finite normals (smoothness and
//      curvature tests, k nearest neighbours through clutterest's kd-tree, pcl/search.hpp);
//   6. cleanup: object pixels no region took (edges, regions below `min_region_points`) join a
//      touching patch (breadth first, 3D steps < `fill_distance`); patches below
//      `min_patch_pixels` give their pixels to their neighbours the same way;
//   7. objects from patches: pcl::LCCPSegmentation over the patch graph (a patch = a
//      pcl::Supervoxel with its centroid and mean normal; touching patches are adjacent) merges
//      convex joints (a box's top and side) and keeps concave ones (two objects) apart;
//   8. segments below `min_segment_pixels` are dropped; ids 1..N by decreasing size.
//   Steps 4-7 run on the bounding box of the object pixels only.
//
// Deterministic: PCL's sample-consensus models draw from their own boost::mt19937 seeded with
// 12345 unless built with random = true; SACSegmentation(false) builds a new model on every
// segment() call, so every call starts from that seed, and RANSAC runs on one thread (its
// default). No std::rand, no time seed. Region growing sorts its seeds by curvature; the cleanup
// is a breadth-first scan in pixel order.
//
// Outcomes on hostile input: no valid depth, no plane within the tilt bound or no pixel above
// the plane -> an all-zero mask (never an exception). A depth image whose size differs from the
// camera's, or invalid settings, throw clutterest::Error.
//
// Wiring: `obs.mask = PclDepthSegmenter{settings}(obs);` before anything reads obs.mask.

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/region_growing.h>
#include <pcl/segmentation/sac_segmentation.h>
// The implementations too, so that these templates are compiled here with our flags: Debian's PCL
// libraries are built for 16-byte Eigen alignment, our code with -march=native for up to 64, and
// a block one side allocates must not be freed by the other (RANSAC's model coefficients were).
#include <pcl/features/impl/integral_image_normal.hpp>
#include <pcl/sample_consensus/impl/ransac.hpp>
#include <pcl/sample_consensus/impl/sac_model_perpendicular_plane.hpp>
#include <pcl/sample_consensus/impl/sac_model_plane.hpp>
#include <pcl/segmentation/impl/lccp_segmentation.hpp>
#include <pcl/segmentation/impl/region_growing.hpp>
#include <pcl/segmentation/impl/sac_segmentation.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/image.hpp"
#include "clutterest/pcl/detail/segmentation_steps.hpp"
#include "clutterest/pcl/search.hpp"
#include "clutterest/sensing/observation.hpp"
#include "clutterest/sensing/segmenter.hpp"

namespace clutterest {

struct DepthSegmentationSettings {
  // ---- input
  float min_depth = 0.05f;  ///< m: depth at or below is no return
  float max_depth = 10.0f;  ///< m: depth beyond is ignored
  // ---- the table (RANSAC plane)
  int plane_stride = 4;            ///< px: RANSAC sees every k-th pixel in u and v
  float plane_distance = 0.004f;   ///< m: RANSAC inlier distance
  float plane_max_tilt = 0.5f;     ///< rad: largest angle of the plane's normal to the camera axis
  int plane_iterations = 200;      ///< RANSAC iterations
  float plane_min_inliers = 0.1f;  ///< share of the sampled valid pixels the plane must hold
  float min_height = 0.006f;       ///< m: object points are at least this above the plane
  // ---- depth smoothing of the objects' crop (pcl::MedianFilter, then pcl::FastBilateralFilter)
  int median_window = 5;             ///< px: median window, 0 = off
  float median_max_move = 0.01f;     ///< m: the median moves no depth further than this
  float bilateral_sigma_s = 3.0f;    ///< px: bilateral spatial sigma, 0 = off
  float bilateral_sigma_r = 0.005f;  ///< m: bilateral range sigma
  // ---- normals (integral images)
  float normal_smoothing = 6.0f;   ///< px: integral-image window (scaled with depth)
  float max_depth_change = 0.01f;  ///< relative depth step that ends a smoothing window
  // ---- region growing
  int neighbours = 10;             ///< k nearest neighbours of region growing
  float smoothness_angle = 0.07f;  ///< rad: largest normal angle between neighbours of a region
  float curvature = 0.05f;         ///< surface variation above which a point seeds no growth
  int min_region_points = 30;      ///< points: smaller regions are left to the cleanup
  // ---- cleanup and merging
  float fill_distance = 0.005f;       ///< m: largest 3D step between neighbour pixels that touch
  int min_patch_pixels = 40;          ///< px: smaller patches join a touching patch before merging
  int min_contact = 3;                ///< px: touching pixel pairs that make two patches adjacent
  float concavity_tolerance = 0.09f;  ///< rad: LCCP merges concave joints with normals closer than this
  int min_segment_pixels = 150;       ///< px: smaller final segments are dropped (id 0)

  /// Throws clutterest::Error naming the first bad field.
  void validate() const {
    CLUTTEREST_CHECK(std::isfinite(min_depth) && std::isfinite(max_depth) && min_depth >= 0 && max_depth > min_depth,
                     "DepthSegmentationSettings: need 0 <= min_depth < max_depth (finite)");
    CLUTTEREST_CHECK(plane_stride >= 1, "DepthSegmentationSettings: plane_stride must be >= 1");
    CLUTTEREST_CHECK(plane_distance > 0 && std::isfinite(plane_distance),
                     "DepthSegmentationSettings: plane_distance must be positive");
    CLUTTEREST_CHECK(plane_max_tilt > 0 && plane_max_tilt < 1.5708f,
                     "DepthSegmentationSettings: plane_max_tilt must be in (0, pi/2) rad");
    CLUTTEREST_CHECK(plane_iterations >= 1, "DepthSegmentationSettings: plane_iterations must be >= 1");
    CLUTTEREST_CHECK(plane_min_inliers > 0 && plane_min_inliers <= 1,
                     "DepthSegmentationSettings: plane_min_inliers must be in (0, 1]");
    CLUTTEREST_CHECK(min_height > plane_distance && std::isfinite(min_height),
                     "DepthSegmentationSettings: min_height must exceed plane_distance");
    CLUTTEREST_CHECK(median_window >= 0 && median_window <= 15,
                     "DepthSegmentationSettings: median_window must be in [0, 15] px");
    CLUTTEREST_CHECK(median_max_move > 0 && std::isfinite(median_max_move),
                     "DepthSegmentationSettings: median_max_move must be positive");
    CLUTTEREST_CHECK(
        bilateral_sigma_s >= 0 && bilateral_sigma_s <= 50 && bilateral_sigma_r > 0 && std::isfinite(bilateral_sigma_r),
        "DepthSegmentationSettings: need bilateral_sigma_s in [0, 50] px and bilateral_sigma_r > 0");
    CLUTTEREST_CHECK(normal_smoothing >= 1 && std::isfinite(normal_smoothing),
                     "DepthSegmentationSettings: normal_smoothing must be >= 1 px");
    CLUTTEREST_CHECK(max_depth_change > 0 && std::isfinite(max_depth_change),
                     "DepthSegmentationSettings: max_depth_change must be positive");
    CLUTTEREST_CHECK(neighbours >= 3, "DepthSegmentationSettings: neighbours must be >= 3");
    CLUTTEREST_CHECK(smoothness_angle > 0 && smoothness_angle < 3.1416f,
                     "DepthSegmentationSettings: smoothness_angle must be in (0, pi) rad");
    CLUTTEREST_CHECK(curvature > 0 && std::isfinite(curvature),
                     "DepthSegmentationSettings: curvature must be positive");
    CLUTTEREST_CHECK(min_region_points >= 1, "DepthSegmentationSettings: min_region_points must be >= 1");
    CLUTTEREST_CHECK(fill_distance > 0 && std::isfinite(fill_distance),
                     "DepthSegmentationSettings: fill_distance must be positive");
    CLUTTEREST_CHECK(min_patch_pixels >= 1, "DepthSegmentationSettings: min_patch_pixels must be >= 1");
    CLUTTEREST_CHECK(min_contact >= 1, "DepthSegmentationSettings: min_contact must be >= 1");
    CLUTTEREST_CHECK(concavity_tolerance >= 0 && concavity_tolerance < 3.1416f,
                     "DepthSegmentationSettings: concavity_tolerance must be in [0, pi) rad");
    CLUTTEREST_CHECK(min_segment_pixels >= 1, "DepthSegmentationSettings: min_segment_pixels must be >= 1");
  }
};

/// What the segmenter found, beyond the mask.
struct DepthSegmentation {
  InstanceMask mask;  ///< 0 = table / background, 1..N objects by decreasing size
  bool table_found = false;
  Eigen::Vector4f plane = Eigen::Vector4f::Zero();  ///< camera frame, n . p + d = 0, n towards the camera
  int regions = 0;                                  ///< regions of the region growing (before cleanup)
  int objects = 0;                                  ///< N
};

class PclDepthSegmenter {
 public:
  using Settings = DepthSegmentationSettings;
  using Cloud = ::pcl::PointCloud<::pcl::PointXYZ>;

  explicit PclDepthSegmenter(Settings settings = {}) : settings_(settings) { settings_.validate(); }
  const Settings& settings() const { return settings_; }

  InstanceMask operator()(const Observation& obs) const { return segment(obs).mask; }

  DepthSegmentation segment(const Observation& obs) const {
    obs.camera.validate();
    const auto& k = obs.camera.intrinsics;
    CLUTTEREST_CHECK(obs.depth.width == k.width && obs.depth.height == k.height,
                     "PclDepthSegmenter: depth image " + std::to_string(obs.depth.width) + " x " +
                         std::to_string(obs.depth.height) + " does not match the camera's " + std::to_string(k.width) +
                         " x " + std::to_string(k.height));
    const Settings& s = settings_;
    DepthSegmentation out;
    out.mask = InstanceMask(obs.depth.width, obs.depth.height, 0);
    const auto full = pcl_detail::organised_cloud(obs.depth, obs.camera, s.min_depth, s.max_depth);
    if (!find_table(*full, out)) return out;

    // Object pixels: above the plane by more than min_height; the crop is the bounding box of
    // those in a 2 x 2 block of them (a lone noisy table pixel would stretch it to the frame).
    const int W = obs.depth.width, H = obs.depth.height;
    int u0 = W, v0 = H, u1 = -1, v1 = -1;
    const Eigen::Vector3f normal = out.plane.head<3>();
    std::vector<std::uint8_t> above(full->size(), 0);
    for (std::size_t i = 0; i < full->size(); ++i) {
      const ::pcl::PointXYZ& p = (*full)[i];
      above[i] = std::isfinite(p.z) && normal.dot(p.getVector3fMap()) + out.plane[3] > s.min_height ? 1 : 0;
    }
    for (int v = 0; v + 1 < H; ++v) {
      for (int u = 0; u + 1 < W; ++u) {
        const auto i = static_cast<std::size_t>(v) * static_cast<std::size_t>(W) + static_cast<std::size_t>(u);
        if (!(above[i] && above[i + 1] && above[i + static_cast<std::size_t>(W)] &&
              above[i + static_cast<std::size_t>(W) + 1]))
          continue;
        u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u + 1), v1 = std::max(v1, v + 1);
      }
    }
    if (u1 < 0) return out;
    const int margin = static_cast<int>(std::ceil(s.normal_smoothing)) + 1;
    u0 = std::max(0, u0 - margin), v0 = std::max(0, v0 - margin);
    u1 = std::min(W - 1, u1 + margin), v1 = std::min(H - 1, v1 + margin);
    const int w = u1 - u0 + 1, h = v1 - v0 + 1;
    // The crop's depth smoothed (off by default), then its object pixels: above on the smoothed depth.
    const auto cloud = pcl_detail::smooth_depth(pcl_detail::crop(*full, u0, v0, w, h), s.median_window,
                                                s.median_max_move, s.bilateral_sigma_s, s.bilateral_sigma_r);
    std::vector<std::uint8_t> object(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
    for (std::size_t i = 0; i < object.size(); ++i) {
      const ::pcl::PointXYZ& p = (*cloud)[i];
      object[i] = std::isfinite(p.z) && normal.dot(p.getVector3fMap()) + out.plane[3] > s.min_height ? 1 : 0;
    }

    // Patches: region growing, then the left-over pixels and the small patches join a neighbour.
    const auto normals = estimate_normals(cloud, object);
    std::vector<std::uint32_t> labels(cloud->size(), 0);
    const std::uint32_t num_patches = grow_regions(cloud, normals, object, labels);
    out.regions = static_cast<int>(num_patches);
    pcl_detail::grow_into(labels, object, *cloud, s.fill_distance);
    if (pcl_detail::drop_small(labels, num_patches, static_cast<std::size_t>(s.min_patch_pixels)) > 0) {
      pcl_detail::grow_into(labels, object, *cloud, s.fill_distance);
    }
    merge_convex(*cloud, *normals, labels, num_patches);
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        out.mask(u0 + u, v0 + v) =
            static_cast<std::uint16_t>(std::min<std::uint32_t>(labels[static_cast<std::size_t>(v * w + u)], 65535));
      }
    }
    out.objects = relabel_by_size(out.mask, static_cast<std::size_t>(s.min_segment_pixels));
    return out;
  }

 private:
  Settings settings_;

  /// RANSAC plane on the strided valid pixels; false when there is none (or too small).
  bool find_table(const Cloud& cloud, DepthSegmentation& out) const {
    const Settings& s = settings_;
    auto sample = std::make_shared<::pcl::Indices>();
    for (std::uint32_t v = 0; v < cloud.height; v += static_cast<std::uint32_t>(s.plane_stride)) {
      for (std::uint32_t u = 0; u < cloud.width; u += static_cast<std::uint32_t>(s.plane_stride)) {
        const auto i = static_cast<::pcl::index_t>(v * cloud.width + u);
        if (std::isfinite(cloud[static_cast<std::size_t>(i)].z)) sample->push_back(i);
      }
    }
    if (sample->size() < 3) return false;
    ::pcl::SACSegmentation<::pcl::PointXYZ> sac(false);  // false: fixed seed (see the file comment)
    sac.setOptimizeCoefficients(true);
    sac.setModelType(::pcl::SACMODEL_PERPENDICULAR_PLANE);
    sac.setMethodType(::pcl::SAC_RANSAC);
    sac.setAxis(Eigen::Vector3f::UnitZ());  // the camera axis
    sac.setEpsAngle(s.plane_max_tilt);
    sac.setDistanceThreshold(s.plane_distance);
    sac.setMaxIterations(s.plane_iterations);
    sac.setInputCloud(Cloud::ConstPtr(&cloud, [](const Cloud*) {}));
    sac.setIndices(sample);
    ::pcl::PointIndices inliers;
    ::pcl::ModelCoefficients coefficients;
    sac.segment(inliers, coefficients);
    if (coefficients.values.size() != 4 ||
        static_cast<float>(inliers.indices.size()) < s.plane_min_inliers * static_cast<float>(sample->size())) {
      return false;
    }
    Eigen::Vector4f plane(coefficients.values[0], coefficients.values[1], coefficients.values[2],
                          coefficients.values[3]);
    const float norm = plane.head<3>().norm();
    if (!(norm > 0) || !plane.allFinite()) return false;
    plane /= norm;
    if (plane[3] < 0) plane = -plane;  // the camera (the origin) on the positive side
    out.plane = plane;
    out.table_found = true;
    return true;
  }

  /// Integral-image normals (covariance method: it also gives the curvature region growing sorts
  /// its seeds by) at the object pixels; NaN elsewhere.
  ::pcl::PointCloud<::pcl::Normal>::Ptr estimate_normals(const Cloud::Ptr& cloud,
                                                         const std::vector<std::uint8_t>& object) const {
    auto indices = std::make_shared<::pcl::Indices>();
    for (std::size_t i = 0; i < object.size(); ++i) {
      if (object[i]) indices->push_back(static_cast<::pcl::index_t>(i));
    }
    ::pcl::PointCloud<::pcl::Normal> part;
    ::pcl::IntegralImageNormalEstimation<::pcl::PointXYZ, ::pcl::Normal> ne;
    ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
    ne.setMaxDepthChangeFactor(settings_.max_depth_change);
    ne.setNormalSmoothingSize(settings_.normal_smoothing);
    ne.setDepthDependentSmoothing(true);
    ne.setInputCloud(cloud);
    ne.setIndices(indices);
    ne.compute(part);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    auto normals = std::make_shared<::pcl::PointCloud<::pcl::Normal>>(cloud->width, cloud->height,
                                                                      ::pcl::Normal(nan, nan, nan, nan));
    for (std::size_t k = 0; k < indices->size() && k < part.size(); ++k)
      (*normals)[static_cast<std::size_t>((*indices)[k])] = part[k];
    return normals;
  }

  /// pcl::RegionGrowing over the object points with finite normals; labels 1..R; returns R.
  std::uint32_t grow_regions(const Cloud::Ptr& cloud, const ::pcl::PointCloud<::pcl::Normal>::Ptr& normals,
                             const std::vector<std::uint8_t>& object, std::vector<std::uint32_t>& labels) const {
    const Settings& s = settings_;
    auto indices = std::make_shared<::pcl::Indices>();
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      const ::pcl::Normal& n = (*normals)[i];
      if (object[i] && std::isfinite(n.normal_x) && std::isfinite(n.curvature))
        indices->push_back(static_cast<::pcl::index_t>(i));
    }
    if (indices->size() < static_cast<std::size_t>(s.neighbours) + 1) return 0;
    ::pcl::RegionGrowing<::pcl::PointXYZ, ::pcl::Normal> rg;
    rg.setSearchMethod(std::make_shared<PclNanoflannSearch>());
    rg.setNumberOfNeighbours(static_cast<unsigned>(s.neighbours));
    rg.setSmoothnessThreshold(s.smoothness_angle);
    rg.setCurvatureThreshold(s.curvature);
    rg.setMinClusterSize(static_cast<::pcl::uindex_t>(s.min_region_points));
    rg.setInputCloud(cloud);
    rg.setInputNormals(normals);
    rg.setIndices(indices);
    std::vector<::pcl::PointIndices> clusters;
    rg.extract(clusters);
    std::uint32_t l = 0;
    for (const ::pcl::PointIndices& c : clusters) {
      ++l;
      for (const ::pcl::index_t i : c.indices) labels[static_cast<std::size_t>(i)] = l;
    }
    return l;
  }

  /// pcl::LCCPSegmentation over the patch graph: touching patches whose connection is convex (or
  /// concave by less than the tolerance) become one segment; labels become segment labels.
  void merge_convex(const Cloud& cloud, const ::pcl::PointCloud<::pcl::Normal>& normals,
                    std::vector<std::uint32_t>& labels, std::uint32_t num_patches) const {
    const Settings& s = settings_;
    const auto patches = pcl_detail::patch_supervoxels(labels, cloud, normals, num_patches);
    const auto adjacency = pcl_detail::patch_adjacency(labels, cloud, s.fill_distance, s.min_contact);
    if (patches.size() < 2 || adjacency.empty()) return;
    ::pcl::LCCPSegmentation<::pcl::PointXYZ> lccp;
    lccp.setConcavityToleranceThreshold(s.concavity_tolerance * 57.29578f);  // PCL takes degrees
    lccp.setSanityCheck(true);
    lccp.setSmoothnessCheck(false, 0.0f, 0.0f);
    lccp.setKFactor(0);
    lccp.setInputSupervoxels(patches, adjacency);
    lccp.segment();
    std::map<std::uint32_t, std::uint32_t> to_segment;
    lccp.getSupervoxelToSegmentMap(to_segment);
    // Segment labels are patch labels (PCL names a segment after one of its patches); patches
    // LCCP did not see keep their own label.
    for (std::uint32_t& l : labels) {
      const auto it = to_segment.find(l);
      if (l != 0 && it != to_segment.end()) l = it->second;
    }
  }
};

static_assert(Segmenter<PclDepthSegmenter>);

}  // namespace clutterest
