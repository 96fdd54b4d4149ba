#include "clutterest_app/policies.hpp"

#include <algorithm>

#include "clutterest/fcl/push_feasibility.hpp"

template struct clutterest::InteractiveExplorer<clutterest_app::AnyShape, clutterest_app::AnyScale,
                                                clutterest_app::Fusion, clutterest_app::Strategy,
                                                clutterest_app::Checker>;

namespace clutterest_app {

using FirstCheck = decltype(Checker::first);

std::vector<std::string> strategy_flags() { return Strategy::flags(); }
std::vector<std::string> checker_flags() { return FirstCheck::flags(); }
std::vector<std::string> fusion_flags() { return Fusion::flags(); }
std::string strategy_help() { return Strategy::help(); }
std::string checker_help() { return FirstCheck::help(); }
std::string fusion_help() { return Fusion::help(); }

Strategy make_strategy(const std::string& flag) { return Strategy(flag); }

Checker make_checker(const std::string& flag) {
  Checker c;
  c.first = FirstCheck(flag);
  return c;
}

clutterest::FeasibilityResult ArmReach::check(const clutterest::Push& p, const clutterest::PushContext& ctx) const {
  if (reach) return reach(p, ctx);
  clutterest::FeasibilityResult r;
  r.feasible = true;
  r.push = p;
  return r;
}

clutterest::FeasibilityResult FclCheck::check(const clutterest::Push& p, const clutterest::PushContext& ctx) const {
  clutterest::PushFeasibility f;
  f.settings = settings;
  return f.check(p, ctx);
}

Fusion make_fusion(const std::string& flag) { return Fusion(flag); }

void adapt_to_sensor(Checker& c, const clutterest::SensorModel& sensor, float table_depth) {
  if (sensor.is_exact()) return;
  const float noise = 3.0f * static_cast<float>(sensor.depth_sigma(table_depth));
  std::visit(
      [&](auto& p) {
        if constexpr (requires { p.settings.unknown_is_obstacle; }) p.settings.unknown_is_obstacle = false;
        if constexpr (requires { p.settings.min_height; })
          p.settings.min_height = std::max(p.settings.min_height, noise);
      },
      c.first.policy);
}

void set_push_geometry(Strategy& s, float distance, float push_height) {
  std::visit(
      [&](auto& p) {
        if constexpr (requires {
                        p.settings.distance;
                        p.settings.push_height;
                      }) {
          p.settings.distance = distance;
          p.settings.push_height = push_height;
        }
      },
      s.policy);
}

}  // namespace clutterest_app
