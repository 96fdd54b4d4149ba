#pragma once
// The paper's uncertainty-guided push (Sec. III-D, Eq. (8)-(9)):
//   Eq. (8): the target is the object of highest mean uncertainty;
//   Eq. (9): the push starts at the target's pixel of maximum uncertainty and points towards its
//            pixel of minimum uncertainty (dense -> sparse); fixed distance (15 cm), parallel to
//            the table.
// The paper's Fig. 4 caption reads start and direction the other way round (start at the minimum,
// push towards the maximum); `Reading::figure4` selects that reading.
// The controls of the 2 x 2 that separates the two uses of the uncertainty (docs/reproduction.md):
// `Target::random` replaces Eq. (8) by a random order of the same targets, `Reading::random`
// replaces Eq. (9) by a random start on the target's footprint and a random direction
// (RandomPush's draw); both draw from PushContext::seed.
// `Reading::exposure` is ours, not the paper's: the Eq. (8) target, pushed along the direction
// ExposurePush predicts to reveal the most of it and of what it hides (its start behind the
// target, where the fingertip can descend: never over the occluder); Eq. (9) when no direction's
// start is free.

#include <algorithm>
#include <numeric>
#include <string_view>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/choice.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/interaction/exposure_push.hpp"
#include "clutterest/interaction/random_push.hpp"
#include "clutterest/interaction/strategy.hpp"

namespace clutterest {

struct UncertaintyGuidedPush {
  static constexpr std::string_view name = "guided";  ///< its name in a Choice (core/choice.hpp)
  enum class Reading {
    equations,  ///< Eq. (9): start at the maximum, towards the minimum (default)
    figure4,    ///< Fig. 4 caption: start at the minimum, towards the maximum
    random,     ///< control: a random start on the target's footprint, a random direction
    exposure,   ///< ours: ExposurePush's best direction on the target (file comment)
  };
  enum class Target {
    uncertainty,  ///< Eq. (8): by decreasing mean uncertainty (default)
    random,       ///< control: the same targets in a random order
  };
  struct Settings {
    float distance = 0.15f;     ///< push length, metres
    float push_height = 0.02f;  ///< height of the pusher tip above the table, metres
    Reading reading = Reading::equations;
    int max_candidates = 0;  ///< 0 = one candidate per eligible object
    Target target = Target::uncertainty;
    int direction_tries = 64;         ///< Reading::random: redraws of a direction whose end leaves the grid
    ExposurePush::Settings exposure;  ///< Reading::exposure (distance and push_height are this one's)
  };
  Settings settings;

  static constexpr std::string_view label = "UncertaintyGuidedPush";
  /// The other reading of the paper and the controls of the 2 x 2 (file comment), by name.
  static std::vector<Preset<UncertaintyGuidedPush>> presets() {
    using P = UncertaintyGuidedPush;
    return {
        {"guided-fig4", "UncertaintyGuidedPush, Fig. 4 reading", [](P& p) { p.settings.reading = Reading::figure4; }},
        {"guided-random-aim", "Eq. (8) target, random aim", [](P& p) { p.settings.reading = Reading::random; }},
        {"random-target", "random target, Eq. (9) aim", [](P& p) { p.settings.target = Target::random; }},
        {"random-target-fig4", "random target, Fig. 4 aim",
         [](P& p) {
           p.settings.target = Target::random;
           p.settings.reading = Reading::figure4;
         }},
        {"random-target-random-aim", "random target, random aim (guided's eligibility)",
         [](P& p) {
           p.settings.target = Target::random;
           p.settings.reading = Reading::random;
         }},
        {"guided-exposure-aim", "Eq. (8) target, exposure aim (ours)",
         [](P& p) { p.settings.reading = Reading::exposure; }},
    };
  }

  /// Eq. (8): the objects above the threshold by decreasing mean; a random order of them
  /// (Target::random) changes with the set the threshold leaves.
  ThresholdDependence threshold_dependence() const {
    return settings.target == Target::random ? ThresholdDependence::dependent : ThresholdDependence::sorted_prefix;
  }

  /// One candidate per uncertain, pushable object, by decreasing mean uncertainty (Eq. (8));
  /// the first one is the paper's choice.
  std::vector<Push> candidates(const PushContext& ctx) const;

  /// Eq. (9) for object k of the map (either reading; not Reading::random, which draws, nor
  /// Reading::exposure, which needs the height map).
  Push push_for(const UncertaintyMap& map, std::size_t k) const {
    CLUTTEREST_CHECK(
        settings.reading != Reading::random && settings.reading != Reading::exposure,
        "UncertaintyGuidedPush::push_for: Reading::random draws and Reading::exposure needs the height map; "
        "use candidates()");
    return eq9(map, k, settings.reading == Reading::equations);
  }

 private:
  /// Eq. (9) (equations = true) or its Fig. 4 reading for object k.
  Push eq9(const UncertaintyMap& map, std::size_t k, bool eq) const {
    const ObjectFootprint& fp = map.objects.at(k);
    CLUTTEREST_CHECK(!fp.empty(), "UncertaintyGuidedPush: object " + std::to_string(k) + " has an empty footprint");
    const Vec2 from = map.grid.centre(eq ? fp.argmax : fp.argmin);
    const Vec2 to = map.grid.centre(eq ? fp.argmin : fp.argmax);
    // A uniform footprint has no gradient: push from the start through the object's centre.
    const Vec2 c = footprint_centroid(map.grid, fp);
    const Vec3 fallback = planar_direction(from, c);
    Push p;
    p.start = Vec3(from.x(), from.y(), settings.push_height);
    p.direction = planar_direction(from, to, fallback);
    p.distance = settings.distance;
    p.object = static_cast<int>(k);
    return p;
  }
};

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE std::vector<Push> UncertaintyGuidedPush::candidates(const PushContext& ctx) const {
  ctx.validate();
  CLUTTEREST_CHECK(settings.distance > 0.0f, "UncertaintyGuidedPush: distance must be positive");
  CLUTTEREST_CHECK(settings.push_height >= 0.0f, "UncertaintyGuidedPush: push_height must be non-negative");
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < ctx.estimates.size(); ++k) {
    if (uncertain_target(ctx, k)) order.push_back(k);
  }
  const auto& objects = ctx.uncertainty.objects;
  Rng rng(ctx.seed);
  if (settings.target == Target::uncertainty) {
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return objects[a].mean > objects[b].mean; });
  } else {
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);  // Fisher-Yates
  }
  if (settings.max_candidates > 0 && order.size() > static_cast<std::size_t>(settings.max_candidates)) {
    order.resize(static_cast<std::size_t>(settings.max_candidates));
  }
  std::vector<Push> out;
  out.reserve(order.size());
  ExposurePush aim;
  aim.settings = settings.exposure;
  aim.settings.distance = settings.distance;
  aim.settings.push_height = settings.push_height;
  for (std::size_t k : order) {
    if (settings.reading == Reading::exposure) {
      const std::vector<ExposurePush::Scored> s = aim.scored_for(ctx, k);
      out.push_back(s.empty() ? eq9(ctx.uncertainty, k, true) : s.front().push);
      continue;
    }
    if (settings.reading != Reading::random) {
      out.push_back(push_for(ctx.uncertainty, k));
      continue;
    }
    CLUTTEREST_CHECK(settings.direction_tries >= 1, "UncertaintyGuidedPush: direction_tries must be >= 1");
    const ObjectFootprint& fp = objects[k];
    const Vec2 s = ctx.uncertainty.grid.centre(fp.pixels[rng.below(fp.pixels.size())]);
    if (auto p = random_direction_push(ctx.uncertainty.grid, s, k, rng, settings.distance, settings.push_height,
                                       settings.direction_tries))
      out.push_back(*p);
  }
  return out;
}
#endif

}  // namespace clutterest
