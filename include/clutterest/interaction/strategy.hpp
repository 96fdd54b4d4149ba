#pragma once
// Interaction strategies (the paper's Sec. III-D): estimates + maps + per-object push counts -> a ranked
// list of candidate pushes (best first; empty = nothing to push). The explorer takes the first
// candidate that the feasibility check accepts.
//
// Budgets and the stop rule (docs/method.md step 7): at most `per_object` pushes per object,
// at most `total` pushes in all, and stop as soon as every object's mean uncertainty is below
// `threshold`.

#include <concepts>
#include <cstdint>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/estimate/estimate.hpp"
#include "clutterest/interaction/push.hpp"
#include "clutterest/uncertainty/map.hpp"

namespace clutterest {

struct PushBudget {
  int per_object = 2;       ///< pushes per object
  int total = 10;           ///< pushes in all
  float threshold = 0.15f;  ///< stop when every object's mean uncertainty is below this

  void validate() const {
    CLUTTEREST_CHECK(per_object >= 0 && total >= 0, "push budget must be non-negative");
    CLUTTEREST_CHECK(threshold >= 0.0f && threshold <= 1.0f,
                     "uncertainty threshold must be in [0, 1], got " + std::to_string(threshold));
  }
};

/// Everything a strategy (and a feasibility checker) sees at one step.
struct PushContext {
  const std::vector<ObjectEstimate>& estimates;
  const HeightMap& heights;
  const UncertaintyMap& uncertainty;
  const std::vector<int>& push_counts;  ///< pushes so far per object (same order as estimates)
  int pushes_done = 0;                  ///< pushes so far in all
  PushBudget budget;
  std::uint64_t seed = 0;  ///< for strategies that draw (derived per step)

  /// Throws unless the sizes agree.
  void validate() const {
    budget.validate();
    CLUTTEREST_CHECK(uncertainty.objects.size() == estimates.size(),
                     "push context: uncertainty map has " + std::to_string(uncertainty.objects.size()) +
                         " objects but there are " + std::to_string(estimates.size()) + " estimates");
    CLUTTEREST_CHECK(push_counts.size() == estimates.size(), "push context: " + std::to_string(push_counts.size()) +
                                                                 " push counts for " +
                                                                 std::to_string(estimates.size()) + " estimates");
  }
};

template <class S>
concept InteractionStrategy = requires(const S s, const PushContext& ctx) {
  { s.candidates(ctx) } -> std::convertible_to<std::vector<Push>>;
};

/// How a strategy's candidates depend on the stop rule's threshold: what decides whether a run
/// recorded at one threshold can be replayed at another (run_experiment's prefix rule).
enum class ThresholdDependence : std::uint8_t {
  independent,    ///< the candidates ignore the threshold
  sorted_prefix,  ///< the objects above it, by decreasing mean: a higher threshold keeps a prefix
  dependent,      ///< anything else: one run per threshold
};

/// A strategy that says how its candidates depend on the threshold. The programs' run-time choice
/// (StrategyChoice) takes only such strategies, so a new one cannot be replayed by a wrong rule.
template <class S>
concept DeclaresThresholdDependence = requires(const S s) {
  { s.threshold_dependence() } -> std::same_as<ThresholdDependence>;
};

enum class StopReason {
  none,              ///< not stopped
  all_certain,       ///< every object's uncertainty is below the threshold
  total_budget,      ///< the total push budget is used up
  no_candidates,     ///< no object may be pushed any more (per-object budgets, empty footprints)
  no_feasible_push,  ///< every candidate was rejected by the feasibility check
  no_objects,        ///< the observation shows no object
};

inline const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::none:
      return "none";
    case StopReason::all_certain:
      return "all_certain";
    case StopReason::total_budget:
      return "total_budget";
    case StopReason::no_candidates:
      return "no_candidates";
    case StopReason::no_feasible_push:
      return "no_feasible_push";
    case StopReason::no_objects:
      return "no_objects";
  }
  return "unknown";
}

/// The stop rule before choosing a push (docs/method.md step 7) on what it reads: every object's
/// mean uncertainty and the pushes so far. No objects, all below the threshold, or the total
/// budget spent. (A recorded run can be replayed with another threshold or budget through it.)
inline StopReason stop_reason(const std::vector<float>& means, int pushes_done, const PushBudget& budget) {
  if (means.empty()) return StopReason::no_objects;
  bool all_certain = true;
  for (float m : means) all_certain = all_certain && m < budget.threshold;
  if (all_certain) return StopReason::all_certain;
  if (pushes_done >= budget.total) return StopReason::total_budget;
  return StopReason::none;
}

/// The stop rule on a push context.
inline StopReason stop_reason(const PushContext& ctx) {
  if (ctx.estimates.empty()) return StopReason::no_objects;
  std::vector<float> means;
  means.reserve(ctx.uncertainty.objects.size());
  for (const auto& o : ctx.uncertainty.objects) means.push_back(o.mean);
  return stop_reason(means, ctx.pushes_done, ctx.budget);
}

/// Object k may still be pushed: per-object budget left and a non-empty footprint.
inline bool pushable(const PushContext& ctx, std::size_t k) {
  return ctx.push_counts[k] < ctx.budget.per_object && !ctx.uncertainty.objects[k].empty();
}

/// Object k is a target of the uncertainty-driven strategies: pushable and not yet certain.
inline bool uncertain_target(const PushContext& ctx, std::size_t k) {
  return pushable(ctx, k) && ctx.uncertainty.objects[k].mean >= ctx.budget.threshold;
}

/// Unit x-y direction from a to b, or `fallback` when they coincide.
inline Vec3 planar_direction(const Vec2& a, const Vec2& b, const Vec3& fallback = Vec3::UnitX()) {
  const Vec2 d = b - a;
  const float n = d.norm();
  if (!(n > 1e-9f)) return fallback;
  return Vec3(d.x() / n, d.y() / n, 0.0f);
}

/// x-y centroid of an object's footprint pixels.
inline Vec2 footprint_centroid(const MapGrid& grid, const ObjectFootprint& fp) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int idx : fp.pixels) c += grid.centre(idx).cast<double>();
  if (!fp.pixels.empty()) c /= static_cast<double>(fp.pixels.size());
  return c.cast<float>();
}

}  // namespace clutterest
