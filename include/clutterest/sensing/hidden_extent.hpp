#pragma once
// Where an object may continue out of sight (amodal completion from one depth image).
//
// The occluded rim of object k: its mask pixels with a neighbour (8-neighbourhood) that is not k
// and whose observed depth is nearer the camera by more than `margin`. There the object's outline
// is the occluder's, not its own, and the object may go on underneath. A neighbour that shows the
// table (farther) is a true edge: the camera saw past it.
//
// The hidden extent grows from the rim across the occluders' pixels (breadth first): each reached
// pixel keeps the depth of the rim pixel it came from and is admitted while the occluder there is
// nearer than that depth by `margin` (the continued surface would be hidden, not in free space;
// sensing/free_space.hpp) and while it lies within `reach` metres (x-y) of that rim point. Each
// admitted pixel gives a hypothesis point on its ray at the rim's depth: the object's visible top
// continued under the occluder, and optionally one at the object's bottom below it.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/sensing/observation.hpp"

namespace clutterest {

struct HiddenExtentSettings {
  float margin = 0.004f;  ///< m along the ray: a neighbour this much nearer occludes
  float reach = 0.05f;    ///< m in x-y: how far under an occluder the object may continue
  int stride = 2;         ///< keep the hypothesis points of every stride-th pixel (u and v)

  void validate() const {
    CLUTTEREST_CHECK(margin >= 0.0f && std::isfinite(margin), "HiddenExtentSettings: margin must be >= 0 and finite");
    CLUTTEREST_CHECK(reach >= 0.0f && std::isfinite(reach), "HiddenExtentSettings: reach must be >= 0 and finite");
    CLUTTEREST_CHECK(stride >= 1 && stride <= 64, "HiddenExtentSettings: stride must be in [1, 64]");
  }
};

struct HiddenExtent {
  std::size_t pixels = 0;    ///< mask pixels of the object with a depth return
  std::size_t boundary = 0;  ///< of those, pixels with a neighbour that is not the object
  std::size_t rim = 0;       ///< of those, pixels with a nearer neighbour (the occluded rim)
  std::size_t reached = 0;   ///< occluder pixels of the hidden extent
  Cloud top;                 ///< hypothesis points at the rim's depth (world frame)

  /// Share of the object's outline that an occluder draws; 0 when it has no outline.
  double rim_fraction() const { return boundary ? static_cast<double>(rim) / static_cast<double>(boundary) : 0.0; }
};

/// The occluded rim and hidden extent of mask id `instance` in `obs` (see the file comment).
CLUTTEREST_INLINE HiddenExtent hidden_extent(const Observation& obs, int instance,
                                             const HiddenExtentSettings& settings = {})
#if CLUTTEREST_DEFINE
{
  settings.validate();
  obs.camera.validate();
  const int w = obs.depth.width, h = obs.depth.height;
  CLUTTEREST_CHECK(w == obs.camera.intrinsics.width && h == obs.camera.intrinsics.height,
                   "hidden_extent: depth image " + std::to_string(w) + " x " + std::to_string(h) +
                       " does not match the camera's " + std::to_string(obs.camera.intrinsics.width) + " x " +
                       std::to_string(obs.camera.intrinsics.height));
  CLUTTEREST_CHECK(obs.mask.width == w && obs.mask.height == h,
                   "hidden_extent: mask size does not match the depth image");
  CLUTTEREST_CHECK(instance >= 1 && instance <= 65535,
                   "hidden_extent: instance must be in [1, 65535], got " + std::to_string(instance));
  auto depth_at = [&](int u, int v) {
    const float d = obs.depth(u, v);
    return d > 0.0f && std::isfinite(d) ? d : 0.0f;
  };
  auto world = [&](int u, int v, float d) -> Vec3 {
    return obs.camera.camera_to_world * obs.camera.unproject(static_cast<float>(u), static_cast<float>(v), d);
  };
  struct Front {
    int u, v;
    float depth;  // of the rim pixel it came from
    Vec2 origin;  // x-y of that rim point
  };
  HiddenExtent out;
  std::vector<std::uint8_t> visited(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
  std::deque<Front> queue;
  const std::uint16_t id = static_cast<std::uint16_t>(instance);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      if (obs.mask(u, v) != id) continue;
      const float d = depth_at(u, v);
      if (d == 0.0f) continue;
      ++out.pixels;
      bool edge = false, occluded = false;
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const int x = u + du, y = v + dv;
          if ((du == 0 && dv == 0) || x < 0 || y < 0 || x >= w || y >= h || obs.mask(x, y) == id) continue;
          edge = true;
          const float n = depth_at(x, y);
          if (n > 0.0f && n < d - settings.margin) occluded = true;
        }
      }
      out.boundary += edge;
      if (occluded) {
        ++out.rim;
        visited[static_cast<std::size_t>(v) * w + u] = 1;
        queue.push_back({u, v, d, world(u, v, d).head<2>()});
      }
    }
  }
  std::vector<Vec3> top;
  const float reach_sq = settings.reach * settings.reach;
  while (!queue.empty()) {
    const Front f = queue.front();
    queue.pop_front();
    for (int dv = -1; dv <= 1; ++dv) {
      for (int du = -1; du <= 1; ++du) {
        const int x = f.u + du, y = f.v + dv;
        if (x < 0 || y < 0 || x >= w || y >= h) continue;
        std::uint8_t& seen = visited[static_cast<std::size_t>(y) * w + x];
        if (seen || obs.mask(x, y) == id) continue;
        const float n = depth_at(x, y);
        if (!(n > 0.0f && n < f.depth - settings.margin)) continue;  // free space or no return
        const Vec3 p = world(x, y, f.depth);
        if ((p.head<2>() - f.origin).squaredNorm() > reach_sq) continue;
        seen = 1;
        ++out.reached;
        if (x % settings.stride == 0 && y % settings.stride == 0) top.push_back(p);
        queue.push_back({x, y, f.depth, f.origin});
      }
    }
  }
  out.top.resize(3, static_cast<Eigen::Index>(top.size()));
  for (std::size_t i = 0; i < top.size(); ++i) out.top.col(static_cast<Eigen::Index>(i)) = top[i];
  return out;
}
#else
    ;
#endif

}  // namespace clutterest
