#pragma once
// What a depth image says about a 3D point (the free-space rule of amodal completion): a point is
// in observed free space when the camera ray through it hits a surface farther away than the point,
// so the camera saw through it and no object can be there. A point at the observed surface is
// on it; a point beyond it is hidden (behind what the camera saw, where an occluded part may be);
// a point outside the image, behind the camera or on a pixel without a return is unknown.
// Depths are compared along the optical axis (both lie on the same pixel ray, so this is the
// comparison of distances along the ray).

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/core/image.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/sensing/camera.hpp"

namespace clutterest {

enum class Space : std::uint8_t {
  unknown = 0,  ///< outside the image, behind the camera, or no depth return
  free = 1,     ///< the camera saw a surface beyond the point: nothing is there
  surface = 2,  ///< within `margin` of the observed surface
  hidden = 3,   ///< behind the observed surface: not seen, may be occupied
};

inline const char* to_string(Space s) {
  switch (s) {
    case Space::free:
      return "free";
    case Space::surface:
      return "surface";
    case Space::hidden:
      return "hidden";
    default:
      return "unknown";
  }
}

/// How the window around a point's pixel decides between "free" and a depth edge.
enum class WindowRule : std::uint8_t {
  /// The free-space rule's: window pixels outside the image or without a return are no evidence
  /// either way (skipped); a window pixel that saw the point's depth or nearer makes it unknown.
  lenient,
  /// The memory's (explore/object_memory.hpp): a window pixel outside the image makes the point
  /// unknown; one without a return, or one that saw the point's depth or nearer, makes it surface
  /// (an edge: never claim free space there).
  strict,
};

struct FreeSpaceSettings {
  float margin = 0.004f;  ///< m along the ray: |point depth - observed depth| <= margin is "surface"
  /// Pixels around the point's pixel that must all agree before a point is called free (0: its
  /// own pixel only; 1: the 3 x 3 block). Guards depth edges, where the nearest pixel may see the
  /// table beside an object's rim while the point lies just inside the rim.
  int window = 1;
  WindowRule rule = WindowRule::lenient;

  void validate() const {
    CLUTTEREST_CHECK(margin >= 0.0f && std::isfinite(margin), "FreeSpaceSettings: margin must be >= 0 and finite");
    CLUTTEREST_CHECK(window >= 0 && window <= 16, "FreeSpaceSettings: window must be in [0, 16]");
  }
};

/// The label of one point `pc` in the camera frame against `depth` seen by `camera` (sizes and
/// settings checked by the caller: classify_space, DepthFrame).
inline Space classify_point(const Vec3& pc, const DepthImage& depth, const Camera& camera,
                            const FreeSpaceSettings& settings) {
  auto observed = [&](long u, long v) {
    const float d = depth(static_cast<int>(u), static_cast<int>(v));
    return d > 0.0f && std::isfinite(d) ? d : 0.0f;
  };
  auto inside = [&](long u, long v) { return u >= 0 && v >= 0 && u < depth.width && v < depth.height; };
  if (!(pc.z() > 0.0f)) return Space::unknown;
  const Vec3 uvz = camera.project(pc);
  const long u = std::lround(uvz.x()), v = std::lround(uvz.y());
  if (!inside(u, v)) return Space::unknown;
  const float d = observed(u, v);
  if (d == 0.0f) return Space::unknown;
  if (pc.z() > d + settings.margin) return Space::hidden;
  if (!(pc.z() < d - settings.margin)) return Space::surface;
  const bool strict = settings.rule == WindowRule::strict;
  const Space edge = strict ? Space::surface : Space::unknown;
  // Free only if every pixel of the window saw beyond the point too.
  for (long dv = -settings.window; dv <= settings.window; ++dv)
    for (long du = -settings.window; du <= settings.window; ++du) {
      const long x = u + du, y = v + dv;
      if (!inside(x, y)) {
        if (strict) return Space::unknown;
        continue;
      }
      const float n = observed(x, y);
      if (n == 0.0f) {
        if (strict) return edge;
        continue;  // no return there: no evidence either way
      }
      if (!(pc.z() < n - settings.margin)) return edge;  // part of the window saw the point's depth or nearer
    }
  return Space::free;
}

/// The label of every column of `points` (world frame) against `depth` seen by `camera`.
CLUTTEREST_INLINE std::vector<Space> classify_space(const Cloud& points, const DepthImage& depth, const Camera& camera,
                                                    const FreeSpaceSettings& settings = {})
#if CLUTTEREST_DEFINE
{
  settings.validate();
  camera.validate();
  CLUTTEREST_CHECK(depth.width == camera.intrinsics.width && depth.height == camera.intrinsics.height,
                   "classify_space: depth image " + std::to_string(depth.width) + " x " + std::to_string(depth.height) +
                       " does not match the camera's " + std::to_string(camera.intrinsics.width) + " x " +
                       std::to_string(camera.intrinsics.height));
  CLUTTEREST_CHECK(points.allFinite(), "classify_space: points must be finite");
  const Pose to_camera = camera.camera_to_world.inverse(Eigen::Isometry);
  std::vector<Space> out(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    out[static_cast<std::size_t>(i)] = classify_point(to_camera * Vec3(points.col(i)), depth, camera, settings);
  return out;
}
#else
    ;
#endif

/// The columns of `points` that are not in observed free space (the rest of a completion), and
/// their indices in `points` (so that per-point values can follow).
inline std::vector<Eigen::Index> outside_free_space(const Cloud& points, const DepthImage& depth, const Camera& camera,
                                                    const FreeSpaceSettings& settings = {}) {
  const std::vector<Space> s = classify_space(points, depth, camera, settings);
  std::vector<Eigen::Index> keep;
  keep.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s[i] != Space::free) keep.push_back(static_cast<Eigen::Index>(i));
  return keep;
}

}  // namespace clutterest
