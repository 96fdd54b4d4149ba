#include "clutterest_app/policies.hpp"

#include <algorithm>

namespace clutterest_app {

std::vector<std::string> strategy_flags() {
  return {"none",
          "guided",
          "guided-fig4",
          "random",
          "exposure",
          "memory-guided",
          "guided-random-aim",
          "random-target",
          "random-target-fig4",
          "random-target-random-aim",
          "guided-exposure-aim"};
}
std::vector<std::string> checker_flags() { return {"fcl", "fcl-shapes", "heightmap", "workspace"}; }
std::vector<std::string> fusion_flags() { return {"radial-exp", "linear", "max"}; }

Strategy make_strategy(const std::string& flag) {
  using G = clutterest::UncertaintyGuidedPush;
  // The guided push and its controls (docs/reproduction.md, "Where the advantage comes from"):
  // {flag, target, reading}.
  struct Variant {
    const char* flag;
    G::Target target;
    G::Reading reading;
  };
  static constexpr Variant variants[] = {
      {"guided-fig4", G::Target::uncertainty, G::Reading::figure4},
      {"guided-random-aim", G::Target::uncertainty, G::Reading::random},
      {"random-target", G::Target::random, G::Reading::equations},
      {"random-target-fig4", G::Target::random, G::Reading::figure4},
      {"random-target-random-aim", G::Target::random, G::Reading::random},
      {"guided-exposure-aim", G::Target::uncertainty, G::Reading::exposure},  // ours (docs/strategies.md)
  };
  for (const Variant& v : variants) {
    if (flag != v.flag) continue;
    Strategy s("guided");
    s.get<G>().settings.target = v.target;
    s.get<G>().settings.reading = v.reading;
    return s;
  }
  return Strategy(flag);
}

Checker make_checker(const std::string& flag) {
  Checker c;
  c.first = decltype(c.first)(flag == "fcl-shapes" ? std::string("fcl") : flag);
  if (flag == "fcl-shapes")
    c.first.get<clutterest::PushFeasibility>().settings.scene = clutterest::PushFeasibility::Scene::estimated_shapes;
  return c;
}

clutterest::FeasibilityResult ArmReach::check(const clutterest::Push& p, const clutterest::PushContext& ctx) const {
  if (reach) return reach(p, ctx);
  clutterest::FeasibilityResult r;
  r.feasible = true;
  r.push = p;
  return r;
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
