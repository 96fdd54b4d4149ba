#pragma once
// Feasibility checks run on a candidate push before it is executed. A checker returns the push
// it accepts (possibly moved or shortened) or a rejection with a reason. Core ships only the
// workspace clip; the collision-checked PushFeasibility (FCL) lives in clutterest/fcl/.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <string>
#include <string_view>

#include "clutterest/interaction/push.hpp"
#include "clutterest/interaction/strategy.hpp"

namespace clutterest {

struct FeasibilityResult {
  bool feasible = false;
  Push push;             ///< the push to execute (start moved / distance clipped as needed)
  float shifted = 0.0f;  ///< how far the start was moved back against the direction, metres
  bool clipped = false;  ///< the distance was shortened to stay in the workspace
  std::string reason;    ///< why it was rejected or changed; empty when accepted unchanged
};

template <class C>
concept PushChecker = requires(const C c, const Push& push, const PushContext& ctx) {
  { c.check(push, ctx) } -> std::convertible_to<FeasibilityResult>;
};

/// Keeps a push inside the workspace rectangle (the map grid shrunk by `margin`): a start outside
/// is rejected; an end outside is clipped to the boundary, and rejected when less than
/// `min_distance` remains.
inline FeasibilityResult clip_to_workspace(const Push& push, const MapGrid& grid, float margin, float min_distance) {
  check_push(push);
  FeasibilityResult r;
  r.push = push;
  const float x0 = grid.x_min + margin, x1 = grid.x_max() - margin;
  const float y0 = grid.y_min() + margin, y1 = grid.y_max - margin;
  const Vec3& s = push.start;
  if (!(s.x() >= x0 && s.x() <= x1 && s.y() >= y0 && s.y() <= y1)) {
    r.reason = "start is outside the workspace";
    return r;
  }
  // Largest t in [0, distance] with start + t * direction inside the rectangle.
  float t = push.distance;
  const Vec3& d = push.direction;
  if (d.x() > 0) t = std::min(t, (x1 - s.x()) / d.x());
  if (d.x() < 0) t = std::min(t, (x0 - s.x()) / d.x());
  if (d.y() > 0) t = std::min(t, (y1 - s.y()) / d.y());
  if (d.y() < 0) t = std::min(t, (y0 - s.y()) / d.y());
  if (t < push.distance) {
    if (t < min_distance) {
      r.reason = "push would leave the workspace after " + std::to_string(t) + " m";
      return r;
    }
    r.push.distance = t;
    r.clipped = true;
    r.reason = "distance clipped to " + std::to_string(t) + " m to stay in the workspace";
  }
  r.feasible = true;
  return r;
}

/// The default checker: workspace clipping only (no collision model).
struct WorkspaceClip {
  static constexpr std::string_view name = "workspace";  ///< its name in a Choice (core/choice.hpp)
  struct Settings {
    float margin = 0.0f;         ///< keep this far inside the map grid, metres
    float min_distance = 0.03f;  ///< reject pushes clipped below this, metres
  };
  Settings settings;

  FeasibilityResult check(const Push& push, const PushContext& ctx) const {
    return clip_to_workspace(push, ctx.uncertainty.grid, settings.margin, settings.min_distance);
  }
};

/// Collision check against the observed height map (no FCL): the fingertip is a vertical
/// cylinder of `radius` whose bottom is `radius` below the push height (a capsule's lower
/// hemisphere, conservatively as a disc). The descent is clear when no observed height within
/// radius + margin of the start (x-y) reaches above that bottom. A blocked start is moved back
/// against the push direction in steps of `step` until clear (at most `max_shift`), otherwise
/// rejected; then the push is clipped to the workspace. Unobserved pixels count as obstacles
/// when `unknown_is_obstacle` (the camera's blind spots next to tall objects).
struct HeightMapClearance {
  static constexpr std::string_view name = "heightmap";  ///< its name in a Choice (core/choice.hpp)
  struct Settings {
    float radius = 0.01f;     ///< fingertip radius, metres
    float margin = 0.005f;    ///< extra clearance around the fingertip, metres
    float step = 0.002f;      ///< shift step, metres
    float max_shift = 0.10f;  ///< give up beyond this, metres
    bool unknown_is_obstacle = true;
    float workspace_margin = 0.0f;
    float min_distance = 0.03f;
  };
  Settings settings;

  /// True when the descent at (x, y) down to the fingertip bottom `bottom` is clear.
  bool descent_clear(const HeightMap& hm, float x, float y, float bottom) const {
    const MapGrid& g = hm.grid;
    const float reach = settings.radius + settings.margin;
    const int r = static_cast<int>(std::ceil(reach / g.resolution)) + 1;
    int u0 = 0, v0 = 0;
    if (!g.pixel(x, y, u0, v0)) return false;
    for (int v = std::max(0, v0 - r); v <= std::min(g.height - 1, v0 + r); ++v) {
      for (int u = std::max(0, u0 - r); u <= std::min(g.width - 1, u0 + r); ++u) {
        if ((g.centre(u, v) - Vec2(x, y)).norm() > reach) continue;
        const float h = hm.height(u, v);
        if (std::isnan(h) ? settings.unknown_is_obstacle : h > bottom) return false;
      }
    }
    return true;
  }

  FeasibilityResult check(const Push& push, const PushContext& ctx) const {
    check_push(push);
    CLUTTEREST_CHECK(settings.radius > 0.0f && settings.step > 0.0f && settings.max_shift >= 0.0f,
                     "HeightMapClearance: radius and step must be positive, max_shift >= 0");
    const HeightMap& hm = ctx.heights;
    const float bottom = push.start.z() - settings.radius;
    FeasibilityResult r;
    r.push = push;
    if (bottom < 0.0f) {
      r.reason = "push height " + std::to_string(push.start.z()) + " m puts the fingertip into the table";
      return r;
    }
    const int steps = static_cast<int>(std::floor(settings.max_shift / settings.step + 1e-4f));
    for (int k = 0; k <= steps; ++k) {
      const float s = static_cast<float>(k) * settings.step;
      const Vec3 start = push.start - s * push.direction;
      if (!descent_clear(hm, start.x(), start.y(), bottom)) continue;
      Push moved = push;
      moved.start = start;
      FeasibilityResult w = clip_to_workspace(moved, hm.grid, settings.workspace_margin, settings.min_distance);
      w.shifted = s;
      if (w.feasible && s > 0.0f) {
        w.reason = "start moved back " + std::to_string(s) + " m to clear the descent" +
                   (w.reason.empty() ? "" : "; " + w.reason);
      }
      return w;
    }
    r.reason = "descent blocked within " + std::to_string(settings.max_shift) + " m behind the start";
    return r;
  }
};

}  // namespace clutterest
