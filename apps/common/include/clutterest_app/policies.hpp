#pragma once
// The policies every program chooses by flag (core/choice.hpp), defined once: the interaction
// strategy, the feasibility check (then a keep-out disk, e.g. under the arm's base, then the
// arm's reach) and the uncertainty fusion, and the explorer built from them with the run-time
// estimators (estimators.hpp). Each program's flag values, help text and errors come from the
// choice's entries (its policies and their presets); run_experiment's methods too
// (clutterest_experiment/names.hpp). A new strategy reaches every program through one entry in
// StrategyOf's list.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "clutterest/explore/explorer.hpp"
#include "clutterest/fcl/push_feasibility_settings.hpp"
#include "clutterest/interaction/choice.hpp"
#include "clutterest/interaction/exposure_push.hpp"
#include "clutterest/interaction/memory_strategy.hpp"
#include "clutterest/interaction/random_push.hpp"
#include "clutterest/interaction/uncertainty_guided.hpp"
#include "clutterest/sensing/sensor_model.hpp"
#include "clutterest/uncertainty/fusion.hpp"
#include "clutterest_app/estimators.hpp"

namespace clutterest_app {

/// The programs' strategies; `Extra` is for tests (a test-only strategy through every derived
/// table).
template <class... Extra>
using StrategyOf =
    clutterest::StrategyChoice<clutterest::NoPush, clutterest::UncertaintyGuidedPush, clutterest::RandomPush,
                               clutterest::ExposurePush, clutterest::MemoryGuidedPush, Extra...>;
using Strategy = StrategyOf<>;
/// The arm's reach, the last check of every program that knows its arm (the simulated UR5's,
/// clutterest_bullet's Ur5ReachCheck): empty, it passes every push.
struct ArmReach {
  static constexpr std::string_view name = "arm-reach";
  std::function<clutterest::FeasibilityResult(const clutterest::Push&, const clutterest::PushContext&)> reach;
  clutterest::FeasibilityResult check(const clutterest::Push& p, const clutterest::PushContext& ctx) const;
  /// Checks with a copy of `c`.
  template <clutterest::PushChecker C>
  void set(C c) {
    reach = [c = std::move(c)](const clutterest::Push& p, const clutterest::PushContext& ctx) {
      return c.check(p, ctx);
    };
  }
};

/// The FCL check (clutterest::PushFeasibility: same name, preset, settings and answers) compiled
/// once, in policies.cpp: FCL's headers, about 10 s of parsing, stay out of every program unit.
struct FclCheck {
  using Settings = clutterest::PushFeasibilitySettings;
  static constexpr std::string_view name = Settings::name;
  static constexpr std::string_view label = Settings::label;
  static std::vector<clutterest::Preset<FclCheck>> presets() {
    return {{Settings::shapes_name, Settings::shapes_label, [](FclCheck& c) { c.settings.use_estimated_shapes(); }}};
  }
  Settings settings;
  clutterest::FeasibilityResult check(const clutterest::Push& p, const clutterest::PushContext& ctx) const;
};

/// The programs' feasibility check: the flag's check, then the keep-out disk, then the arm's reach.
struct Checker {
  clutterest::CheckerChoice<FclCheck, clutterest::HeightMapClearance, clutterest::WorkspaceClip> first;
  clutterest::KeepOutDisk keep_out;
  ArmReach reach;
  clutterest::FeasibilityResult check(const clutterest::Push& p, const clutterest::PushContext& ctx) const {
    return clutterest::check_after(clutterest::check_after(first.check(p, ctx), keep_out, ctx), reach, ctx);
  }
};
static_assert(clutterest::PushChecker<Checker>);
using Fusion = clutterest::FusionChoice<clutterest::RadialExpFusion, clutterest::LinearFusion, clutterest::MaxFusion,
                                        clutterest::EitherFusion>;

/// The programs' explorer (run_experiment adds the memory: clutterest::MemoryExplorer with the
/// same policies).
using Explorer = clutterest::InteractiveExplorer<AnyShape, AnyScale, Fusion, Strategy, Checker>;
}  // namespace clutterest_app
// Its members are compiled once, in policies.cpp (run(), a template over the world, is not).
extern template struct clutterest::InteractiveExplorer<clutterest_app::AnyShape, clutterest_app::AnyScale,
                                                       clutterest_app::Fusion, clutterest_app::Strategy,
                                                       clutterest_app::Checker>;
namespace clutterest_app {

/// The flag values of each point (for CLI::IsMember), in the choices' entry order.
std::vector<std::string> strategy_flags();
std::vector<std::string> checker_flags();
std::vector<std::string> fusion_flags();
/// The help text of each point's flag: every value with its label.
std::string strategy_help();
std::string checker_help();
std::string fusion_help();

/// A strategy by flag: a policy's name or one of its presets (guided-fig4: the guided push with the
/// paper's Fig. 4 reading of start and direction; the controls of docs/reproduction.md).
Strategy make_strategy(const std::string& flag);
/// A checker by flag: fcl, fcl-shapes (FCL against the estimated shapes instead of the height
/// map), heightmap or workspace; the keep-out disk is off (radius 0) and the reach empty (the
/// programs with an arm set it).
Checker make_checker(const std::string& flag);
Fusion make_fusion(const std::string& flag);

/// The checks read a noisy camera's height map: a table pixel counts as an obstacle only above
/// 3 sigma of the sensor's depth noise at `table_depth` (metres from the camera), and pixels the
/// sensor lost (stereo shadows, edges, steep walls; docs/sensor.md) are not obstacles. No change
/// for an exact sensor.
void adapt_to_sensor(Checker& c, const clutterest::SensorModel& sensor, float table_depth);

/// Push length and tip height (metres) of the chosen strategy, when it has them.
void set_push_geometry(Strategy& s, float distance, float push_height);

}  // namespace clutterest_app
