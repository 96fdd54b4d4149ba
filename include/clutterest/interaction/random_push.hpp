#pragma once
// Random baselines (the paper does not say how its random actions were drawn), both with a random
// direction and the same fixed distance:
//   Start::footprint  a random object, a random start on its footprint;
//   Start::region     a start uniform over the box that the objects' footprints occupy, the push
//                     counted against the object whose footprint lies nearest to it.
// Reproducible per seed (PushContext::seed); the push's end stays on the map grid (directions
// that would leave it are redrawn).

#include <cmath>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

#include "clutterest/core/choice.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/interaction/strategy.hpp"

namespace clutterest {

/// A push of `distance` from `start` (x-y) at `push_height`, counted against object `k`, along a
/// uniformly random planar direction whose end stays on `grid`; none when `tries` draws all leave it.
inline std::optional<Push> random_direction_push(const MapGrid& grid, const Vec2& start, std::size_t k, Rng& rng,
                                                 float distance, float push_height, int tries) {
  for (int t = 0; t < tries; ++t) {
    const double a = rng.uniform(0.0, 6.283185307179586);
    const Vec3 d(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)), 0.0f);
    const Vec2 e = start + distance * d.head<2>();
    if (!grid.contains(e.x(), e.y())) continue;
    Push p;
    p.start = Vec3(start.x(), start.y(), push_height);
    p.direction = d;
    p.distance = distance;
    p.object = static_cast<int>(k);
    return p;
  }
  return std::nullopt;
}

struct RandomPush {
  static constexpr std::string_view name = "random";  ///< its name in a Choice (core/choice.hpp)
  enum class Start { footprint, region };
  struct Settings {
    Start start = Start::footprint;
    float distance = 0.15f;
    float push_height = 0.02f;
    int num_candidates = 8;       ///< independent draws, in draw order (fallbacks for feasibility)
    bool only_uncertain = false;  ///< draw only among objects above the threshold
    int direction_tries = 64;     ///< redraws of a direction whose end leaves the grid
  };
  Settings settings;

  static constexpr std::string_view label = "RandomPush";
  static std::vector<Preset<RandomPush>> presets() {
    return {{"random-region", "RandomPush, start anywhere in the heap",
             [](RandomPush& p) { p.settings.start = Start::region; }}};
  }

  /// Drawn among the objects above the threshold only with only_uncertain.
  ThresholdDependence threshold_dependence() const {
    return settings.only_uncertain ? ThresholdDependence::dependent : ThresholdDependence::independent;
  }

  std::vector<Push> candidates(const PushContext& ctx) const {
    ctx.validate();
    CLUTTEREST_CHECK(settings.distance > 0.0f, "RandomPush: distance must be positive");
    CLUTTEREST_CHECK(settings.num_candidates >= 1, "RandomPush: num_candidates must be >= 1");
    std::vector<std::size_t> eligible;
    for (std::size_t k = 0; k < ctx.estimates.size(); ++k) {
      if (settings.only_uncertain ? uncertain_target(ctx, k) : pushable(ctx, k)) eligible.push_back(k);
    }
    std::vector<Push> out;
    if (eligible.empty()) return out;
    const MapGrid& g = ctx.uncertainty.grid;
    // The box the eligible objects' footprints occupy (region starts).
    Vec2 lo = Vec2::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
    if (settings.start == Start::region)
      for (std::size_t k : eligible)
        for (auto px : ctx.uncertainty.objects[k].pixels) {
          lo = lo.cwiseMin(g.centre(px));
          hi = hi.cwiseMax(g.centre(px));
        }
    Rng rng(ctx.seed);
    for (int c = 0; c < settings.num_candidates; ++c) {
      std::size_t k = 0;
      Vec2 s;
      if (settings.start == Start::footprint) {
        k = eligible[rng.below(eligible.size())];
        const ObjectFootprint& fp = ctx.uncertainty.objects[k];
        s = g.centre(fp.pixels[rng.below(fp.pixels.size())]);
      } else {
        s = Vec2(static_cast<float>(rng.uniform(lo.x(), hi.x())), static_cast<float>(rng.uniform(lo.y(), hi.y())));
        float best = std::numeric_limits<float>::infinity();
        for (std::size_t j : eligible)
          for (auto px : ctx.uncertainty.objects[j].pixels) {
            const float d2 = (g.centre(px) - s).squaredNorm();
            if (d2 < best) {
              best = d2;
              k = j;
            }
          }
      }
      if (auto p =
              random_direction_push(g, s, k, rng, settings.distance, settings.push_height, settings.direction_tries))
        out.push_back(*p);
    }
    return out;
  }
};

}  // namespace clutterest
