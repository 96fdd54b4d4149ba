// Example 02: your own push strategy in the library's perception-action loop.
//
//   custom_strategy [away-from-neighbour | guided | random]
//
// A strategy turns what the robot currently believes (per-object estimates, the top-down height
// and uncertainty maps, pushes so far) into a ranked list of candidate pushes; the explorer
// executes the first one its feasibility check accepts, observes again, and repeats until the
// stop rule. This strategy singulates: the most uncertain object slides sideways out of line
// with its nearest neighbour (a push across the line joining their centres, started beside the
// object, so the pusher never descends between touching objects). The world is ScriptedWorld:
// boxes ray-cast by a top-down camera and moved by the pusher, no physics engine. Prints the
// strategies on offer, every push chosen and why the loop stopped.
//
// Chosen at run time beside the library's strategies (a StrategyChoice, core/choice.hpp), the
// strategy needs a `name`, optionally a `label`, and says how its candidates depend on the stop
// rule's threshold. In this project's programs the same three declarations and one entry in the
// type list of `clutterest_app::StrategyOf` (apps/common/include/clutterest_app/policies.hpp)
// give it `--strategy` in ur5_push_loop and plan_push, and the methods X and X-memory in
// run_experiment, with their help texts and report labels (docs/architecture.md).

#include <clutterest/estimate/passthrough.hpp>
#include <clutterest/explore/explorer.hpp>
#include <clutterest/explore/scripted_world.hpp>
#include <clutterest/interaction/choice.hpp>
#include <clutterest/interaction/random_push.hpp>
#include <clutterest/interaction/uncertainty_guided.hpp>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <string_view>
using namespace clutterest;

struct AwayFromNeighbourPush {
  static constexpr std::string_view name = "away-from-neighbour";  // its flag
  static constexpr std::string_view label = "singulate sideways (example 02)";
  float distance = 0.10f;   // push length, metres
  float height = 0.02f;     // pusher tip above the table, metres
  float clearance = 0.02f;  // the push starts this far outside the object's footprint

  // The objects above the threshold by decreasing mean: a higher threshold keeps a prefix.
  ThresholdDependence threshold_dependence() const { return ThresholdDependence::sorted_prefix; }

  std::vector<Push> candidates(const PushContext& ctx) const {
    ctx.validate();
    const MapGrid& grid = ctx.uncertainty.grid;
    std::vector<std::pair<float, Push>> ranked;  // (mean uncertainty, push)
    for (std::size_t k = 0; k < ctx.estimates.size(); ++k) {
      if (!uncertain_target(ctx, k)) continue;  // budget left, footprint, above the threshold
      const ObjectFootprint& fp = ctx.uncertainty.objects[k];
      const Vec2 c = footprint_centroid(grid, fp);
      Vec2 neighbour = Vec2::Zero();  // none: the workspace centre
      float nearest = std::numeric_limits<float>::infinity();
      for (std::size_t j = 0; j < ctx.estimates.size(); ++j) {
        const Vec2 o = ctx.estimates[j].frame.centroid.head<2>();
        if (j != k && (o - c).norm() < nearest) nearest = (o - c).norm(), neighbour = o;
      }
      const Vec3 line = planar_direction(neighbour, c);
      const Vec3 dir = c.y() >= neighbour.y() ? Vec3(-line.y(), line.x(), 0) : Vec3(line.y(), -line.x(), 0);
      float radius = 0.0f;  // of the footprint about its centroid
      for (int idx : fp.pixels) radius = std::max(radius, (grid.centre(idx) - c).norm());
      const Push p{Vec3(c.x(), c.y(), height) - (radius + clearance) * dir, dir, distance, static_cast<int>(k)};
      ranked.emplace_back(fp.mean, p);
    }
    std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<Push> out;
    for (const auto& r : ranked) out.push_back(r.second);  // the most uncertain object first
    return out;
  }
};
static_assert(InteractionStrategy<AwayFromNeighbourPush>);

using Strategy = StrategyChoice<AwayFromNeighbourPush, UncertaintyGuidedPush, RandomPush>;

int main(int argc, char** argv) try {
  std::printf("strategies: %s\n", Strategy::help().c_str());
  const Strategy strategy(argc > 1 ? argv[1] : "away-from-neighbour");  // an unknown name: an error listing them
  // Three boxes touching in a row, 5 cm tall, at the table centre.
  ScriptedWorld world({ScriptedObject::box({-0.04f, 0.0f}, {0.04f, 0.04f, 0.05f}),
                       ScriptedObject::box({0.0f, 0.0f}, {0.04f, 0.06f, 0.05f}),
                       ScriptedObject::box({0.04f, 0.0f}, {0.04f, 0.04f, 0.05f})});
  // Shape, scale, fusion, strategy, feasibility check. The passthrough estimators need no model
  // (example 01 shows the learned ones); HeightMapClearance moves a push start off any object.
  InteractiveExplorer<PassthroughShape, PassthroughScale, RadialExpFusion, Strategy, HeightMapClearance> ex;
  ex.strategy = strategy;
  ex.settings.budget.per_object = 1;  // push every object once at most
  ex.settings.seed = 1;
  const ExplorationResult r = ex.run(world);
  for (const ExplorationStep& s : r.steps) {
    if (!s.push) continue;
    const Push& p = *s.push;
    std::printf(
        "push %d: object %d (track %d, mean uncertainty %.3f) from (%.3f, %.3f) along (%.3f, %.3f) for %.3f m: %s\n",
        s.index, p.object, s.tracks[static_cast<std::size_t>(p.object)],
        s.object_uncertainty[static_cast<std::size_t>(p.object)], p.start.x(), p.start.y(), p.direction.x(),
        p.direction.y(), p.distance, to_string(s.outcome->status));
  }
  std::printf("stop: %s after %d pushes (%d executed)\n", to_string(r.stop), r.pushes, r.executed);
  for (const ScriptedObject& o : world.objects) std::printf("box now at (%.3f, %.3f)\n", o.centre.x(), o.centre.y());
  return 0;
} catch (const Error& e) {
  std::fprintf(stderr, "custom_strategy: error: %s\n", e.what());
  return 1;
}
