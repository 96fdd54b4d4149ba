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

struct FreeSpaceSettings {
  float margin = 0.004f;  ///< m along the ray: |point depth - observed depth| <= margin is "surface"
  /// Pixels around the point's pixel that must all agree before a point is called free (0: its
  /// own pixel only; 1: the 3 x 3 block). Guards depth edges, where the nearest pixel may see the
  /// table beside an object's rim while the point lies just inside the rim.
  int window = 1;

  void validate() const {
    CLUTTEREST_CHECK(margin >= 0.0f && std::isfinite(margin), "FreeSpaceSettings: margin must be >= 0 and finite");
    CLUTTEREST_CHECK(window >= 0 && window <= 16, "FreeSpaceSettings: window must be in [0, 16]");
  }
};

/// The label of every column of `points` (world frame) against `depth` seen by `camera`.
inline std::vector<Space> classify_space(const Cloud& points, const DepthImage& depth, const Camera& camera,
                                         const FreeSpaceSettings& settings = {}) {
  settings.validate();
  camera.validate();
  CLUTTEREST_CHECK(depth.width == camera.intrinsics.width && depth.height == camera.intrinsics.height,
                   "classify_space: depth image " + std::to_string(depth.width) + " x " + std::to_string(depth.height) +
                       " does not match the camera's " + std::to_string(camera.intrinsics.width) + " x " +
                       std::to_string(camera.intrinsics.height));
  CLUTTEREST_CHECK(points.allFinite(), "classify_space: points must be finite");
  const Pose to_camera = camera.camera_to_world.inverse(Eigen::Isometry);
  auto observed = [&](int u, int v) {
    const float d = depth(u, v);
    return d > 0.0f && std::isfinite(d) ? d : 0.0f;
  };
  std::vector<Space> out(static_cast<std::size_t>(points.cols()), Space::unknown);
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Vec3 pc = to_camera * Vec3(points.col(i));
    if (!(pc.z() > 0.0f)) continue;
    const Vec3 uvz = camera.project(pc);
    const long u = std::lround(uvz.x()), v = std::lround(uvz.y());
    if (u < 0 || v < 0 || u >= depth.width || v >= depth.height) continue;
    const float d = observed(static_cast<int>(u), static_cast<int>(v));
    if (d == 0.0f) continue;
    Space s = Space::surface;
    if (pc.z() > d + settings.margin) {
      s = Space::hidden;
    } else if (pc.z() < d - settings.margin) {
      s = Space::free;  // only if every pixel of the window saw beyond the point too
      for (long dv = -settings.window; dv <= settings.window && s == Space::free; ++dv) {
        for (long du = -settings.window; du <= settings.window; ++du) {
          const long x = u + du, y = v + dv;
          if (x < 0 || y < 0 || x >= depth.width || y >= depth.height) continue;
          const float n = observed(static_cast<int>(x), static_cast<int>(y));
          if (n == 0.0f) continue;  // no return there: no evidence either way
          if (!(pc.z() < n - settings.margin)) {
            s = Space::unknown;  // a depth edge: part of the window saw the point's depth or nearer
            break;
          }
        }
      }
    }
    out[static_cast<std::size_t>(i)] = s;
  }
  return out;
}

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
