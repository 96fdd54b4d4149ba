#pragma once
// What ObjectMemory (explore/object_memory.hpp) reads from an observation: the partial view of
// every mask id, the depth frame kept for visibility tests, and the top-down masks of pass 1.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/sensing/free_space.hpp"
#include "clutterest/sensing/observation.hpp"
#include "clutterest/uncertainty/map.hpp"

namespace clutterest {

// ---- views of an observation -----------------------------------------------------------------

/// One object's part of an observation: its mask id and its partial cloud (world frame).
struct PartialView {
  int instance = 0;
  Cloud points = Cloud(3, 0);
};

/// The partial cloud of every mask id with at least `min_points` valid depth pixels, in ascending
/// id order (the explorer's order of estimates).
CLUTTEREST_INLINE std::vector<PartialView> partial_views(const Observation& obs, int min_points = 10)
#if CLUTTEREST_DEFINE
{
  obs.camera.validate();
  CLUTTEREST_CHECK(obs.depth.width == obs.camera.intrinsics.width && obs.depth.height == obs.camera.intrinsics.height,
                   "observation: depth image " + std::to_string(obs.depth.width) + " x " +
                       std::to_string(obs.depth.height) + " does not match the camera's " +
                       std::to_string(obs.camera.intrinsics.width) + " x " +
                       std::to_string(obs.camera.intrinsics.height));
  CLUTTEREST_CHECK(obs.mask.width == obs.depth.width && obs.mask.height == obs.depth.height,
                   "observation: instance mask size does not match the depth image");
  CLUTTEREST_CHECK(min_points >= 1, "partial_views: min_points must be >= 1");
  std::map<int, std::vector<Vec3>> points;
  for (int v = 0; v < obs.depth.height; ++v) {
    for (int u = 0; u < obs.depth.width; ++u) {
      const int id = obs.mask(u, v);
      const float d = obs.depth(u, v);
      if (id == 0 || !(d > 0.0f) || !std::isfinite(d)) continue;
      points[id].push_back(obs.camera.camera_to_world *
                           obs.camera.unproject(static_cast<float>(u), static_cast<float>(v), d));
    }
  }
  std::vector<PartialView> out;
  for (const auto& [id, pts] : points) {
    if (static_cast<int>(pts.size()) < min_points) continue;
    PartialView pv;
    pv.instance = id;
    pv.points.resize(3, static_cast<Eigen::Index>(pts.size()));
    for (std::size_t i = 0; i < pts.size(); ++i) pv.points.col(static_cast<Eigen::Index>(i)) = pts[i];
    out.push_back(std::move(pv));
  }
  return out;
}
#else
    ;
#endif

/// The clouds of the views, in order.
inline std::vector<Cloud> view_clouds(const std::vector<PartialView>& views) {
  std::vector<Cloud> out;
  out.reserve(views.size());
  for (const auto& v : views) out.push_back(v.points);
  return out;
}

// ---- visibility in a depth frame -------------------------------------------------------------

/// One observation's depth image and camera, kept for the memory's visibility tests: what the
/// frame says of a world point is sensing/free_space.hpp's classification (hidden = something in
/// front of it hid it; surface = the camera saw a surface there; free = the camera saw past it)
/// with the strict window rule (an edge is never called free).
struct DepthFrame {
  DepthImage depth;
  Camera camera;
  Pose world_to_camera = Pose::Identity();

  DepthFrame() = default;
  DepthFrame(DepthImage d, const Camera& c)
      : depth(std::move(d)), camera(c), world_to_camera(c.camera_to_world.inverse(Eigen::Isometry)) {
    camera.validate();
    CLUTTEREST_CHECK(depth.width == camera.intrinsics.width && depth.height == camera.intrinsics.height,
                     "DepthFrame: depth image size does not match the camera");
  }

  /// The label of `p_world`, with `tol` (m) as the surface margin and the 3 x 3 strict window.
  Space visibility(const Vec3& p_world, float tol) const {
    FreeSpaceSettings s;
    s.margin = tol;
    s.window = 1;
    s.rule = WindowRule::strict;
    return classify_point(world_to_camera * p_world, depth, camera, s);
  }

  /// Share of `points` that this frame sees through (0 for an empty cloud).
  float seen_through_fraction(const Cloud& points, float tol) const {
    if (points.cols() == 0) return 0.0f;
    Eigen::Index n = 0;
    for (Eigen::Index i = 0; i < points.cols(); ++i) n += visibility(points.col(i), tol) == Space::free;
    return static_cast<float>(n) / static_cast<float>(points.cols());
  }
};

// ---- top-down masks --------------------------------------------------------------------------

/// Top-down pixels (linear indices, ascending, unique) of the points that fall on the grid.
inline std::vector<int> footprint_pixels(const Cloud& points, const MapGrid& grid) {
  std::vector<int> px;
  px.reserve(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    int u = 0, v = 0;
    if (grid.pixel(points(0, i), points(1, i), u, v)) px.push_back(v * grid.width + u);
  }
  std::sort(px.begin(), px.end());
  px.erase(std::unique(px.begin(), px.end()), px.end());
  return px;
}

/// IoU of two ascending pixel lists (0 when both are empty).
inline float pixel_iou(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.empty() && b.empty()) return 0.0f;
  std::size_t i = 0, j = 0, inter = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i] < b[j]) {
      ++i;
    } else if (b[j] < a[i]) {
      ++j;
    } else {
      ++inter, ++i, ++j;
    }
  }
  return static_cast<float>(inter) / static_cast<float>(a.size() + b.size() - inter);
}

}  // namespace clutterest
