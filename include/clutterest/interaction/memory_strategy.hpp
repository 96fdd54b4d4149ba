#pragma once
// MemoryGuidedPush: the paper's uncertainty-guided push (Eq. (8)-(9)) where a region already seen
// is no longer worth a push (docs/memory.md, "Strategy").
//
// It reads the footprints' `seen` flags: with the memory map (uncertainty/memory_map.hpp) a pixel
// is seen when any view so far observed the object there; with the plain map, when the current
// view does. For object k with footprint F_k (pixels p, uncertainty u(p)):
//   value V_k = (1 / |F_k|) * sum over p in F_k, not seen, of u(p)
//     (Eq. (8)'s mean uncertainty with the seen pixels counted as 0: what is left to learn);
//   targets: objects that may be pushed (budget left), whose mean is at or above the threshold
//     (the paper's eligibility) and whose value is at least min_value, by decreasing V_k;
//   push (Eq. (9) on the unseen pixels): start at the unseen pixel of highest u, towards the
//     footprint's pixel of lowest u, `distance` long, parallel to the table.
// An object whose remaining uncertainty lies only in regions already seen gets no push: with no
// target left the strategy returns nothing and the explorer stops (no_candidates), unless
// fallback_to_guided, in which case the paper's choice (UncertaintyGuidedPush) is returned.

#include <algorithm>
#include <string_view>
#include <vector>

#include "clutterest/interaction/strategy.hpp"
#include "clutterest/interaction/uncertainty_guided.hpp"

namespace clutterest {

struct MemoryGuidedPush {
  static constexpr std::string_view name = "memory-guided";  ///< its name in a Choice (core/choice.hpp)
  static constexpr std::string_view label = "MemoryGuidedPush";
  /// Its value reads what earlier views saw: the experiments run it with the memory only.
  static constexpr bool needs_memory = true;
  struct Settings {
    float distance = 0.15f;     ///< push length, metres
    float push_height = 0.02f;  ///< pusher tip height above the table, metres
    float min_value = 0.01f;    ///< objects with less unseen uncertainty per pixel are not targets
    int max_candidates = 0;     ///< 0 = one candidate per target
    bool fallback_to_guided = false;
  };
  Settings settings;

  /// V_k of every object (0 for an empty footprint).
  static std::vector<float> unseen_values(const UncertaintyMap& map) {
    std::vector<float> v(map.objects.size(), 0.0f);
    for (std::size_t k = 0; k < map.objects.size(); ++k) {
      const ObjectFootprint& fp = map.objects[k];
      if (fp.empty()) continue;
      double sum = 0.0;
      for (std::size_t j = 0; j < fp.pixels.size(); ++j)
        if (!fp.seen[j]) sum += fp.uncertainty[j];
      v[k] = static_cast<float>(sum / static_cast<double>(fp.pixels.size()));
    }
    return v;
  }

  /// Targets above the threshold, ordered by their unseen value rather than their mean.
  ThresholdDependence threshold_dependence() const { return ThresholdDependence::dependent; }

  std::vector<Push> candidates(const PushContext& ctx) const {
    ctx.validate();
    CLUTTEREST_CHECK(settings.distance > 0.0f, "MemoryGuidedPush: distance must be positive");
    CLUTTEREST_CHECK(settings.push_height >= 0.0f, "MemoryGuidedPush: push_height must be non-negative");
    CLUTTEREST_CHECK(settings.min_value >= 0.0f, "MemoryGuidedPush: min_value must be non-negative");
    const std::vector<float> value = unseen_values(ctx.uncertainty);
    std::vector<std::size_t> order;
    for (std::size_t k = 0; k < ctx.estimates.size(); ++k) {
      if (uncertain_target(ctx, k) && value[k] >= settings.min_value && value[k] > 0.0f) order.push_back(k);
    }
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return value[a] > value[b]; });
    if (settings.max_candidates > 0 && order.size() > static_cast<std::size_t>(settings.max_candidates))
      order.resize(static_cast<std::size_t>(settings.max_candidates));
    std::vector<Push> out;
    out.reserve(order.size());
    for (std::size_t k : order) out.push_back(push_for(ctx.uncertainty, k));
    if (out.empty() && settings.fallback_to_guided) {
      UncertaintyGuidedPush guided;
      guided.settings.distance = settings.distance;
      guided.settings.push_height = settings.push_height;
      guided.settings.max_candidates = settings.max_candidates;
      return guided.candidates(ctx);
    }
    return out;
  }

  /// Eq. (9) restricted to the unseen pixels of object k (which must have one).
  Push push_for(const UncertaintyMap& map, std::size_t k) const {
    const ObjectFootprint& fp = map.objects.at(k);
    int from = -1;
    float best = -1.0f;
    for (std::size_t j = 0; j < fp.pixels.size(); ++j) {
      if (fp.seen[j] || !(fp.uncertainty[j] > best)) continue;
      best = fp.uncertainty[j];
      from = fp.pixels[j];
    }
    CLUTTEREST_CHECK(from >= 0, "MemoryGuidedPush: object " + std::to_string(k) + " has no unseen pixel");
    const Vec2 a = map.grid.centre(from);
    const Vec2 b = map.grid.centre(fp.argmin);
    const Vec3 fallback = planar_direction(a, footprint_centroid(map.grid, fp));
    Push p;
    p.start = Vec3(a.x(), a.y(), settings.push_height);
    p.direction = planar_direction(a, b, fallback);
    p.distance = settings.distance;
    p.object = static_cast<int>(k);
    return p;
  }
};

static_assert(InteractionStrategy<MemoryGuidedPush>);

}  // namespace clutterest
