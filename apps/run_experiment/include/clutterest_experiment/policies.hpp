#pragma once
// The methods' policies (clutterest_app/policies.hpp configured per method), the explorer they
// make, and the prefix rule's stop step (the library's stop rule replayed on a recorded run).

#include "clutterest_app/estimators.hpp"
#include "clutterest_app/policies.hpp"
#include "clutterest_app/recording_world.hpp"
#include "clutterest_app/tracking.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/explore/memory_explorer.hpp"
#include "clutterest/interaction/exposure_push.hpp"
#include "clutterest/interaction/memory_strategy.hpp"
#include "clutterest/interaction/random_push.hpp"
#include "clutterest/interaction/uncertainty_guided.hpp"
#include "clutterest/uncertainty/fusion.hpp"
#include "clutterest_experiment/names.hpp"
#include "clutterest_experiment/prefix_rule.hpp"
#include "clutterest_experiment/records.hpp"

namespace clutterest_experiment {

// The estimators (learned | paper | prism) and their estimate reuse: clutterest_app/estimators.hpp.
using clutterest_app::AnyScale;
using clutterest_app::AnyShape;
using clutterest_app::EstimateCache;
using clutterest_app::Estimators;

using clutterest_app::Checker;
using clutterest_app::Fusion;
using clutterest_app::Strategy;

/// The explorer of every method (policies: clutterest_app/policies.hpp): with memory.enabled =
/// false (the paper's methods) its run() is InteractiveExplorer::run; the "-memory" methods track
/// objects with PCL GICP + ICP (clutterest_app/tracking.hpp, compiled once).
using Explorer =
    clutterest::MemoryExplorer<AnyShape, AnyScale, Fusion, Strategy, Checker, clutterest_app::TrackingRegistration>;
}  // namespace clutterest_experiment
// Its members are compiled once, in src/episode.cpp (run(), a template over the world, is not).
extern template struct clutterest::MemoryExplorer<clutterest_app::AnyShape, clutterest_app::AnyScale,
                                                  clutterest_app::Fusion, clutterest_app::Strategy,
                                                  clutterest_app::Checker, clutterest_app::TrackingRegistration>;
namespace clutterest_experiment {

/// The strategy of a method (names.hpp's table): its strategy flag (a policy or a preset:
/// guided-fig4 reads the paper's Fig. 4 caption, random-region starts anywhere in the heap); the
/// paper's random baseline always pushes: enough independent draws that one passes the
/// feasibility check even in a pile (8 draws ran out on challenging scenes). A method and its
/// memory twin get the same strategy.
inline Strategy make_strategy(const std::string& method) {
  Strategy s = clutterest_app::make_strategy(find_method(method).strategy);
  if (s.holds<clutterest::RandomPush>()) s.get<clutterest::RandomPush>().settings.num_candidates = 64;
  return s;
}

/// How a strategy's candidates depend on the threshold: the strategy's own declaration
/// (StrategyChoice takes no strategy without one).
inline ThresholdRule threshold_rule(const Strategy& s) { return s.threshold_dependence(); }

/// The feasibility check of every method: the height-map clearance (or the workspace clip), then
/// the arm's dead zone: the overhead UR5 cannot reach the table under its own base, so a push whose
/// sweep passes within `dead_radius` of the base (x-y) is rejected and the strategy's next
/// candidate is tried (measured: every `unreachable` push of a trial sweep started or ended within
/// 0.14 m of the base).
inline Checker make_checker(const std::string& name, const clutterest::Vec2& base_xy, float dead_radius) {
  Checker c = clutterest_app::make_checker(name);
  c.keep_out.settings.centre = base_xy;
  c.keep_out.settings.radius = dead_radius;
  return c;
}

}  // namespace clutterest_experiment
