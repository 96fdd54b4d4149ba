#pragma once
// Run-time choices of the interaction policies (core/choice.hpp), a "no push" strategy for the
// paper's Baseline, and checkers that compose: a keep-out disk (a region the arm cannot reach)
// and a sequence of two checkers.
//
//   using Strategy = StrategyChoice<NoPush, UncertaintyGuidedPush, RandomPush>;
//   using Checker = CheckerSequence<CheckerChoice<HeightMapClearance, WorkspaceClip>, KeepOutDisk>;

#include <algorithm>
#include <string>
#include <string_view>
#include <vector>

#include "clutterest/core/choice.hpp"
#include "clutterest/interaction/feasibility.hpp"
#include "clutterest/interaction/strategy.hpp"

namespace clutterest {

/// The paper's Baseline: never pushes.
struct NoPush {
  static constexpr std::string_view name = "none";
  static constexpr std::string_view label = "Baseline (no push)";
  std::vector<Push> candidates(const PushContext&) const { return {}; }
  ThresholdDependence threshold_dependence() const { return ThresholdDependence::independent; }
};

/// Every strategy of the choice says how its candidates depend on the threshold (no default).
template <InteractionStrategy... Ts>
  requires(DeclaresThresholdDependence<Ts>&&...)
struct StrategyChoice : Choice<Ts...> {
  using Choice<Ts...>::Choice;
  std::vector<Push> candidates(const PushContext& ctx) const {
    return this->visit([&](const auto& s) -> std::vector<Push> { return s.candidates(ctx); });
  }
  /// The chosen strategy's own answer (with its settings).
  ThresholdDependence threshold_dependence() const {
    return this->visit([](const auto& s) { return s.threshold_dependence(); });
  }
};

template <PushChecker... Ts>
struct CheckerChoice : Choice<Ts...> {
  using Choice<Ts...>::Choice;
  FeasibilityResult check(const Push& p, const PushContext& ctx) const {
    return this->visit([&](const auto& c) -> FeasibilityResult { return c.check(p, ctx); });
  }
};

/// Rejects a push whose sweep (start to end, x-y) passes within `radius` of `centre`: e.g. the
/// table under an overhead arm's base, which the arm cannot reach.
struct KeepOutDisk {
  static constexpr std::string_view name = "keep-out";
  struct Settings {
    Vec2 centre = Vec2::Zero();
    float radius = 0.0f;  ///< metres; 0 = no keep-out
  };
  Settings settings;

  /// x-y distance from the centre to the segment start -> end of `p`.
  float distance(const Push& p) const {
    const Vec2 a = p.start.head<2>(), b = p.end().head<2>(), c = settings.centre;
    const Vec2 ab = b - a;
    const float t = ab.squaredNorm() > 0.0f ? std::clamp((c - a).dot(ab) / ab.squaredNorm(), 0.0f, 1.0f) : 0.0f;
    return (a + t * ab - c).norm();
  }
  FeasibilityResult check(const Push& p, const PushContext&) const {
    check_push(p);
    CLUTTEREST_CHECK(settings.radius >= 0.0f, "KeepOutDisk: radius must be >= 0");
    FeasibilityResult r;
    r.push = p;
    r.feasible = !(settings.radius > 0.0f && distance(p) < settings.radius);
    if (!r.feasible)
      r.reason = "the sweep passes within " + std::to_string(settings.radius) + " m of the keep-out centre";
    return r;
  }
};

/// `next` on the push an earlier check accepted as `a` (moved or clipped); the shift, clip flag
/// and reasons of both are kept. A rejected `a` is returned as it is.
template <PushChecker Next>
FeasibilityResult check_after(FeasibilityResult a, const Next& next, const PushContext& ctx) {
  if (!a.feasible) return a;
  FeasibilityResult b = next.check(a.push, ctx);
  b.shifted += a.shifted;
  b.clipped = b.clipped || a.clipped;
  if (!a.reason.empty()) b.reason = b.reason.empty() ? a.reason : a.reason + "; " + b.reason;
  return b;
}

/// `first`, then `then` on the push `first` accepted (check_after).
template <PushChecker First, PushChecker Then>
struct CheckerSequence {
  First first;
  Then then;
  FeasibilityResult check(const Push& p, const PushContext& ctx) const {
    return check_after(first.check(p, ctx), then, ctx);
  }
};

}  // namespace clutterest
