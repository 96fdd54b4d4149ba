#pragma once
// ExposurePush: a new strategy (docs/strategies.md). Instead of pushing from an object's most
// uncertain pixel (Eq. (8)-(9)), it scores candidate pushes by what they are predicted to reveal.
//
// For every pushable object o and K directions d, the pusher starts behind o (on the line
// through o's visible centroid along d, `standoff` behind o's back edge) and pushes `distance`.
// Prediction (rigid translation of o's visible pixels V_o, no physics):
//   clearance c: how far V_o slides along d before it overlaps another object's visible pixels
//                (or leaves the grid), in steps of `step`, at most distance - standoff;
//   revealed   R: uncertainty that becomes visible when o moves by c:
//       sum over p in V_o no longer covered by o after the move of W_o(p), the highest unseen
//       uncertainty of another object at p (their hidden parts under o), plus
//       sum over o's own unseen pixels that are hidden by another object now and land on
//       observed table after the move (o's hidden parts coming out from under a neighbour);
//   score = R + separation_weight * (c / (distance - standoff)) * sum over F_o of u_o(p).
// Candidates whose start the fingertip cannot descend to (another object there) are dropped:
// the feasibility check would move them behind the neighbour and push that one instead.
// The second term rewards moving an uncertain object into free space (it separates masks and
// exposes its sides to the camera); the first rewards uncovering what lies beneath.

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/interaction/strategy.hpp"

namespace clutterest {

struct ExposurePush {
  static constexpr std::string_view name = "exposure";  ///< its name in a Choice (core/choice.hpp)
  static constexpr std::string_view label = "ExposurePush (new)";
  struct Settings {
    float distance = 0.15f;           ///< push length, metres (same as the paper's)
    float push_height = 0.02f;        ///< pusher tip height, metres
    int directions = 16;              ///< candidate directions per object, evenly spaced
    float standoff = 0.02f;           ///< start this far behind the object's back edge, metres
    float band = 0.01f;               ///< half-width of the strip that defines the back edge, metres
    float step = 0.01f;               ///< clearance sliding step, metres
    float separation_weight = 0.25f;  ///< weight of the separation term
    float table_height = 0.005f;      ///< unlabelled points above this count as obstacles
    float pusher_radius = 0.01f;      ///< fingertip radius for the access test, metres
    float access_margin = 0.005f;     ///< extra clearance around the fingertip, metres
    bool require_access = true;       ///< drop candidates whose start is not free for the descent
    int max_candidates = 32;          ///< length of the ranked list
  };
  Settings settings;

  struct Scored {
    Push push;
    float score = 0.0f;
    float clearance = 0.0f;  ///< metres
    float revealed = 0.0f;
  };

  /// True when no observed point within pusher_radius + access_margin of `xy` is above
  /// `bottom` (unobserved pixels do not block here; the feasibility check decides on those).
  bool descent_free(const HeightMap& hm, const Vec2& xy, float bottom) const {
    const MapGrid& g = hm.grid;
    const float reach = settings.pusher_radius + settings.access_margin;
    int u0 = 0, v0 = 0;
    if (!g.pixel(xy.x(), xy.y(), u0, v0)) return false;
    const int r = static_cast<int>(std::ceil(reach / g.resolution)) + 1;
    for (int v = std::max(0, v0 - r); v <= std::min(g.height - 1, v0 + r); ++v) {
      for (int u = std::max(0, u0 - r); u <= std::min(g.width - 1, u0 + r); ++u) {
        if ((g.centre(u, v) - xy).norm() > reach) continue;
        if (hm.observed(u, v) && hm.height(u, v) > bottom) return false;
      }
    }
    return true;
  }

  /// Every pushable object is scored by what a push would reveal; the threshold plays no part.
  ThresholdDependence threshold_dependence() const { return ThresholdDependence::independent; }

  std::vector<Push> candidates(const PushContext& ctx) const {
    std::vector<Push> out;
    for (const Scored& s : scored(ctx)) out.push_back(s.push);
    return out;
  }

  /// All candidates with their scores, best first (at most max_candidates).
  std::vector<Scored> scored(const PushContext& ctx) const {
    const Layers layers = prepare(ctx);
    std::vector<Scored> all;
    for (std::size_t k = 0; k < ctx.estimates.size(); ++k) score_object(ctx, layers, k, all);
    rank(all, static_cast<std::size_t>(settings.max_candidates));
    return all;
  }

  /// The candidates of object k alone, best first (empty when it is not pushable, has no visible
  /// pixel, or no direction's start is free for the descent).
  std::vector<Scored> scored_for(const PushContext& ctx, std::size_t k) const {
    const Layers layers = prepare(ctx);
    CLUTTEREST_CHECK(k < ctx.estimates.size(), "ExposurePush::scored_for: object " + std::to_string(k) +
                                                   " out of range (" + std::to_string(ctx.estimates.size()) +
                                                   " objects)");
    std::vector<Scored> all;
    score_object(ctx, layers, k, all);
    rank(all, all.size());
    return all;
  }

 private:
  /// What every object's scoring shares: the highest unseen uncertainty per pixel and whose it
  /// is, and each object's visible pixels.
  struct Layers {
    Image<float> hidden;
    Image<std::uint16_t> hidden_owner;
    std::vector<std::vector<int>> visible;
  };

  Layers prepare(const PushContext& ctx) const {
    ctx.validate();
    const Settings& st = settings;
    CLUTTEREST_CHECK(st.distance > st.standoff && st.standoff >= 0.0f,
                     "ExposurePush: distance must exceed standoff >= 0");
    CLUTTEREST_CHECK(st.directions >= 1 && st.step > 0.0f && st.max_candidates >= 1,
                     "ExposurePush: directions, step and max_candidates must be positive");
    const MapGrid& g = ctx.uncertainty.grid;
    const HeightMap& hm = ctx.heights;
    CLUTTEREST_CHECK(hm.instance.width == g.width && hm.instance.height == g.height,
                     "ExposurePush: height map and uncertainty map sizes differ");
    const std::size_t n = ctx.estimates.size();
    Layers L{Image<float>(g.width, g.height, 0.0f), Image<std::uint16_t>(g.width, g.height, 0),
             std::vector<std::vector<int>>(n)};
    for (std::size_t k = 0; k < n; ++k) {
      const ObjectFootprint& fp = ctx.uncertainty.objects[k];
      for (std::size_t j = 0; j < fp.pixels.size(); ++j) {
        if (fp.seen[j]) continue;
        const std::size_t idx = static_cast<std::size_t>(fp.pixels[j]);
        if (fp.uncertainty[j] > L.hidden.data[idx]) {
          L.hidden.data[idx] = fp.uncertainty[j];
          L.hidden_owner.data[idx] = static_cast<std::uint16_t>(k + 1);
        }
      }
    }
    for (int idx = 0; idx < g.size(); ++idx) {
      const std::uint16_t l = hm.instance.data[static_cast<std::size_t>(idx)];
      if (l >= 1 && l <= n) L.visible[l - 1].push_back(idx);
    }
    return L;
  }

  static void rank(std::vector<Scored>& all, std::size_t keep) {
    std::stable_sort(all.begin(), all.end(), [](const Scored& a, const Scored& b) { return a.score > b.score; });
    if (all.size() > keep) all.resize(keep);
  }

  /// Appends object k's candidates, one per direction whose start is free (file comment).
  void score_object(const PushContext& ctx, const Layers& L, std::size_t k, std::vector<Scored>& all) const;
};

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE void ExposurePush::score_object(const PushContext& ctx, const Layers& L, std::size_t k,
                                                  std::vector<Scored>& all) const {
  const Settings& st = settings;
  const MapGrid& g = ctx.uncertainty.grid;
  const HeightMap& hm = ctx.heights;
  const std::vector<int>& vis = L.visible[k];
  if (!pushable(ctx, k) || vis.empty()) return;
  const float travel = st.distance - st.standoff;
  const int max_steps = std::max(1, static_cast<int>(std::floor(travel / st.step + 1e-4f)));
  const std::uint16_t label = static_cast<std::uint16_t>(k + 1);
  const ObjectFootprint& fp = ctx.uncertainty.objects[k];
  double mass = 0.0;
  for (float u : fp.uncertainty) mass += u;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int idx : vis) c += g.centre(idx).cast<double>();
  const Vec2 centroid = (c / static_cast<double>(vis.size())).cast<float>();

  for (int j = 0; j < st.directions; ++j) {
    const double a = 6.283185307179586 * j / st.directions;
    const Vec2 d(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)));
    const Vec2 lat(-d.y(), d.x());
    // Back edge: the smallest projection on d within the strip around the centre line.
    float back = 0.0f, back_all = 0.0f;
    bool in_band = false;
    for (std::size_t i = 0; i < vis.size(); ++i) {
      const Vec2 q = g.centre(vis[i]) - centroid;
      const float s = q.dot(d);
      back_all = i == 0 ? s : std::min(back_all, s);
      if (std::abs(q.dot(lat)) <= st.band) {
        back = in_band ? std::min(back, s) : s;
        in_band = true;
      }
    }
    if (!in_band) back = back_all;
    const Vec2 start = centroid + (back - st.standoff) * d;
    // Access: the fingertip must be able to descend there (no object above its bottom).
    if (st.require_access && !descent_free(hm, start, st.push_height - st.pusher_radius)) continue;

    // Clearance: slide V_o along d until it overlaps another object or leaves the grid.
    int free_steps = 0;
    for (int s = 1; s <= max_steps; ++s) {
      const Vec2 t = (static_cast<float>(s) * st.step) * d;
      bool blocked = false;
      for (int idx : vis) {
        const Vec2 q = g.centre(idx) + t;
        int u = 0, v = 0;
        if (!g.pixel(q.x(), q.y(), u, v)) {
          blocked = true;
          break;
        }
        const std::uint16_t l = hm.instance(u, v);
        if (l == label) continue;
        if (l != 0 || (hm.observed(u, v) && hm.height(u, v) > st.table_height)) {
          blocked = true;
          break;
        }
      }
      if (blocked) break;
      free_steps = s;
    }
    const float clearance = static_cast<float>(free_steps) * st.step;
    const Vec2 t = clearance * d;

    // Revealed uncertainty after moving o by t.
    double revealed = 0.0;
    if (free_steps > 0) {
      for (int idx : vis) {
        const std::size_t i = static_cast<std::size_t>(idx);
        if (L.hidden_owner.data[i] == 0 || L.hidden_owner.data[i] == label) continue;
        const Vec2 q = g.centre(idx) - t;  // which pixel of o ends up here
        int u = 0, v = 0;
        const bool still = g.pixel(q.x(), q.y(), u, v) && hm.instance(u, v) == label;
        if (!still) revealed += L.hidden.data[i];
      }
      for (std::size_t i = 0; i < fp.pixels.size(); ++i) {
        if (fp.seen[i]) continue;
        const std::size_t idx = static_cast<std::size_t>(fp.pixels[i]);
        const std::uint16_t now = hm.instance.data[idx];
        if (now == 0 || now == label) continue;  // not hidden by a neighbour
        const Vec2 q = g.centre(fp.pixels[i]) + t;
        int u = 0, v = 0;
        if (g.pixel(q.x(), q.y(), u, v) && hm.instance(u, v) == 0 && hm.observed(u, v) &&
            hm.height(u, v) <= st.table_height) {
          revealed += fp.uncertainty[i];
        }
      }
    }
    Scored sc;
    sc.push.start = Vec3(start.x(), start.y(), st.push_height);
    sc.push.direction = Vec3(d.x(), d.y(), 0.0f);
    sc.push.distance = st.distance;
    sc.push.object = static_cast<int>(k);
    sc.clearance = clearance;
    sc.revealed = static_cast<float>(revealed);
    sc.score = static_cast<float>(revealed + st.separation_weight * (clearance / travel) * mass);
    all.push_back(sc);
  }
}
#endif

}  // namespace clutterest
