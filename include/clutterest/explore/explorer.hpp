#pragma once
// InteractiveExplorer: the perception-action loop (docs/method.md steps 1-7).
//   observe -> per-object scale and shape estimation -> fusion (Eq. (7)) -> height and
//   uncertainty maps -> stop rule -> strategy (ranked candidates) -> feasibility check (first
//   accepted candidate) -> push -> repeat.
// Every step is recorded: the estimates, the maps, the candidates and their checks, the push and
// the world's outcome.
//
// Per-object budgets need to know which object of a new observation is which object of the
// previous one: match_objects (explore/exploration_step.hpp) gives the tracks.

#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <tuple>
#include <vector>

#include "clutterest/core/parallel.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/estimate/estimate.hpp"
#include "clutterest/explore/completion.hpp"
#include "clutterest/explore/exploration_step.hpp"
#include "clutterest/explore/partial_views.hpp"
#include "clutterest/explore/world.hpp"
#include "clutterest/interaction/feasibility.hpp"
#include "clutterest/interaction/strategy.hpp"
#include "clutterest/sensing/free_space.hpp"
#include "clutterest/sensing/hidden_extent.hpp"
#include "clutterest/sensing/support.hpp"
#include "clutterest/uncertainty/fusion.hpp"
#include "clutterest/uncertainty/map.hpp"

namespace clutterest {

/// The default per-step callback of InteractiveExplorer::run: does nothing.
/// A shape estimator that also reads the view its partial cloud came from (the known-objects
/// estimator judges its fits by the free-space rule); the explorers hand it the observation.
template <class E>
concept ViewShapeEstimatorLike = ShapeEstimatorLike<E> &&
    requires(const E e, const Cloud& partial, const ObjectFrame& frame, const ScaleEstimate& scale, std::uint64_t seed,
             const Observation& view) {
  { e.estimate(partial, frame, scale, seed, view) } -> std::convertible_to<ShapeEstimate>;
};

/// Step 3 for one object: its shape, from the view as well where the estimator reads it.
template <ShapeEstimatorLike E>
ShapeEstimate estimate_shape(const E& shape, const ObjectEstimate& e, std::uint64_t seed, const Observation& obs) {
  if constexpr (ViewShapeEstimatorLike<E>)
    return shape.estimate(e.partial, e.frame, e.scale, seed, obs);
  else
    return shape.estimate(e.partial, e.frame, e.scale, seed);
}

struct NoStepCallback {
  void operator()(const ExplorationStep&) const {}
};

template <ShapeEstimatorLike ShapeEst, ScaleEstimatorLike ScaleEst, UncertaintyFusion Fusion,
          InteractionStrategy Strategy, PushChecker Checker = WorkspaceClip>
struct InteractiveExplorer {
  struct Settings {
    PushBudget budget;            ///< 2 per object, 10 in all, threshold 0.15
    MapBuilder::Settings map;     ///< grid (500 x 500, 2 mm), splat, unseen rule
    int threads = 1;              ///< per-object threads of estimation and the uncertainty map (0 = all cores)
    std::uint64_t seed = 0;       ///< run(): track t is seeded derive_seed(seed, t); see estimate()
    int min_object_points = 10;   ///< smaller instances are ignored
    float match_iou = 0.3f;       ///< see match_objects
    float match_distance = 0.2f;  ///< metres
    bool keep_maps = true;        ///< keep every step's map images in the record
    /// Remove completed points in observed free space before fusion (remove_free_space_points).
    bool carve_free_space = true;
    FreeSpaceSettings free_space;
    /// The hidden extent under occluders (docs/uncertainty.md): fused with the shape (Eq. 7) and
    /// projected onto the map; part of the estimate itself (amodal completion) when at least
    /// `join_hidden_min_rim` of the object's outline is drawn by occluders (never when unset),
    /// else only in ObjectEstimate::hidden (the map's, not the score's).
    bool extend_hidden = true;
    HiddenExtentSettings hidden;
    float hidden_uncertainty = 1.0f;  ///< U_shape of the hidden-extent points
    std::optional<float> join_hidden_min_rim = 0.3f;
    /// run(): a push the world did not execute (unreachable, collision, failed, rejected) is not
    /// chosen again: a later candidate starting within avoid_distance (metres) of it with a
    /// direction within acos(avoid_cos) of its direction is refused. Compared twice: the candidate
    /// against the failed candidates and checked pushes, and again after the checker moved it.
    /// Negative: never refused.
    float avoid_distance = 0.01f;
    float avoid_cos = 0.985f;
    /// The completion's bottom on what the object rests on (sensing/support.hpp): points below the
    /// support seen around the object are lifted onto it, before the free-space rule. On by
    /// default (docs/results.md, "Objects that rest on others": 18 of 187 objects better, none worse).
    SupportSettings support;

    void validate() const {
      free_space.validate();
      support.validate();
      hidden.validate();
      CLUTTEREST_CHECK(hidden_uncertainty >= 0.0f && hidden_uncertainty <= 1.0f,
                       "explorer: hidden_uncertainty must be in [0, 1]");
      CLUTTEREST_CHECK(!join_hidden_min_rim || (*join_hidden_min_rim >= 0.0f && *join_hidden_min_rim <= 1.0f),
                       "explorer: join_hidden_min_rim must be in [0, 1] (unset: never in the shape)");
      CLUTTEREST_CHECK(std::isfinite(avoid_distance) && avoid_cos >= -1.0f && avoid_cos <= 1.0f,
                       "explorer: need a finite avoid_distance and avoid_cos in [-1, 1]");
    }
  };

  ShapeEst shape;
  ScaleEst scale;
  Fusion fusion;
  Strategy strategy;
  Checker checker;
  Settings settings;

  /// Step 1 on one observation: one ObjectEstimate per mask id with at least min_object_points
  /// valid pixels (ascending id), with its partial cloud and object frame; nothing estimated yet.
  std::vector<ObjectEstimate> segment(const Observation& obs) const {
    CLUTTEREST_CHECK(settings.min_object_points >= 1, "explorer: min_object_points must be >= 1");
    std::vector<ObjectEstimate> out;
    for (PartialView& v : partial_views(obs, settings.min_object_points)) {
      ObjectEstimate e;
      e.instance = v.instance;
      e.partial = std::move(v.points);
      e.frame = object_frame(e.partial);
      out.push_back(std::move(e));
    }
    return out;
  }

  /// Steps 2-4 on segmented objects of `obs`: scale, shape, the free-space rule, fusion. Object
  /// i is seeded with derive_seed(seed, keys[i]); the result does not depend on the thread count.
  void complete(std::vector<ObjectEstimate>& objects, const std::vector<std::uint64_t>& keys,
                const Observation& obs) const {
    CLUTTEREST_CHECK(keys.size() == objects.size(), "explorer: need one seed key per object");
    settings.validate();
    parallel_for(objects.size(), settings.threads,
                 [&](std::size_t i) { complete_object(objects[i], derive_seed(settings.seed, keys[i]), obs); });
  }

  /// Steps 2-4 for one segmented object (partial cloud and frame set), seeded with `seed`:
  /// scale, shape, then finish(). Both explorers' perception runs it.
  void complete_object(ObjectEstimate& e, std::uint64_t seed, const Observation& obs) const {
    e.scale = scale.estimate(e.partial, e.frame, derive_seed(seed, 0));
    e.shape = estimate_shape(shape, e, derive_seed(seed, 1), obs);
    finish(e, obs);
  }

  /// After estimation, per object: the support (when enabled), the free-space rule, the hidden
  /// extent, fusion (Eq. 7).
  void finish(ObjectEstimate& e, const Observation& obs) const {
    if (settings.support.enabled && e.shape.points.cols() > 0) {
      const SupportEstimate sup = support_height(obs, e.instance, settings.support);
      if (sup.on_object) rest_on_support(e.shape.points, sup.z);
    }
    if (settings.carve_free_space) remove_free_space_points(e.shape, obs, settings.free_space);
    e.hidden.resize(3, 0);
    e.hidden_fused.resize(0);
    if (settings.extend_hidden && e.shape.points.cols() > 0) {
      const HiddenExtent he = hidden_extent(obs, e.instance, settings.hidden);
      const ShapeEstimate h = hidden_prism(he, e.shape.points.row(2).minCoeff(), settings.hidden_uncertainty);
      if (h.points.cols() > 0) {
        // Eq. (7) over the object with its hidden extent (one centre, one radius), then split.
        ShapeEstimate all = concat_shapes(e.shape, h);
        Scalars fused = fusion.fuse(all, e.scale);
        if (settings.join_hidden_min_rim && he.rim_fraction() >= *settings.join_hidden_min_rim) {
          e.shape = std::move(all);
          e.fused = std::move(fused);
        } else {
          const Eigen::Index m = e.shape.points.cols();
          e.fused = fused.head(m);
          e.hidden = h.points;
          e.hidden_fused = fused.tail(h.points.cols());
        }
        return;
      }
    }
    e.fused = fusion.fuse(e.shape, e.scale);
  }

  /// Steps 1-4 on one observation with the seed keys of a single view: object i (ascending
  /// mask id) gets key step * 1000 + i.
  std::vector<ObjectEstimate> estimate(const Observation& obs, int step) const {
    std::vector<ObjectEstimate> out = segment(obs);
    std::vector<std::uint64_t> keys(out.size());
    for (std::size_t i = 0; i < out.size(); ++i) keys[i] = static_cast<std::uint64_t>(step) * 1000u + i;
    complete(out, keys, obs);
    return out;
  }

  /// Steps 1-5 on one observation: estimates and maps (push_counts all 0, tracks empty).
  ExplorationStep perceive(const Observation& obs, int index) const {
    ExplorationStep rec;
    rec.index = index;
    rec.estimates = estimate(obs, index);
    map_step(obs, rec);
    return rec;
  }

  /// Step 5 for estimated objects: height map, uncertainty map, per-object means.
  void map_step(const Observation& obs, ExplorationStep& rec) const {
    const MapBuilder builder{settings.map};
    rec.heights = builder.heights(obs, rec.estimates, settings.threads);
    rec.uncertainty = builder.uncertainty(rec.estimates, rec.heights, settings.threads);
    rec.object_uncertainty = rec.uncertainty.object_means();
    rec.push_counts.assign(rec.estimates.size(), 0);
  }

  /// Steps 6-7 for a perceived step (with rec.push_counts set): the stop rule, the strategy's
  /// ranked candidates and the feasibility checks. Sets rec.candidates, rec.checks, rec.push
  /// (the first accepted candidate) and rec.stop (none when a push was chosen). This is the call
  /// a robot integration makes once per observation.
  /// `failed`: pushes the world did not execute earlier in this run (see Settings::avoid_distance).
  void choose(ExplorationStep& rec, int pushes_done, const std::vector<Push>& failed = {}) const {
    settings.budget.validate();
    CLUTTEREST_CHECK(rec.push_counts.size() == rec.estimates.size(),
                     "explorer: push_counts must have one entry per estimate");
    const PushContext ctx{rec.estimates,
                          rec.heights,
                          rec.uncertainty,
                          rec.push_counts,
                          pushes_done,
                          settings.budget,
                          derive_seed(settings.seed ^ 0x5eed5eed5eedull, static_cast<std::uint64_t>(rec.index))};
    rec.candidates.clear();
    rec.checks.clear();
    rec.push.reset();
    rec.stop = stop_reason(ctx);
    if (rec.stop != StopReason::none) return;
    rec.candidates = strategy.candidates(ctx);
    for (const Push& c : rec.candidates) {
      FeasibilityResult r;
      if (c.object >= 0 && (static_cast<std::size_t>(c.object) >= rec.estimates.size() ||
                            rec.push_counts[static_cast<std::size_t>(c.object)] >= settings.budget.per_object)) {
        r.push = c;
        r.reason = "object " + std::to_string(c.object) + " has no push budget left";
      } else if (repeats_failed(c, failed)) {
        r.push = c;
        r.reason = "the same push was not executed before in this run";
      } else {
        r = checker.check(c, ctx);
        // The checker may move the start onto a push that failed (as proposed or as sent).
        if (r.feasible && repeats_failed(r.push, failed)) {
          r.feasible = false;
          r.reason = "the checked push was not executed before in this run";
        }
      }
      rec.checks.push_back(r);
      if (r.feasible) {
        rec.push = r.push;
        return;
      }
    }
    rec.stop = rec.candidates.empty() ? StopReason::no_candidates : StopReason::no_feasible_push;
  }

  /// The candidate starts where a failed push started and points the same way.
  bool repeats_failed(const Push& c, const std::vector<Push>& failed) const {
    if (settings.avoid_distance < 0.0f) return false;
    for (const Push& f : failed)
      if ((c.start.head<2>() - f.start.head<2>()).norm() <= settings.avoid_distance &&
          c.direction.head<2>().normalized().dot(f.direction.head<2>().normalized()) >= settings.avoid_cos)
        return true;
    return false;
  }

  /// Runs the loop on `world` until the stop rule (or a budget) ends it. `on_step(step)` is
  /// called with every recorded step as soon as it is complete (after its push was executed),
  /// e.g. to write figures or log progress while the loop runs.
  template <World W, class OnStep = NoStepCallback>
  ExplorationResult run(W& world, OnStep&& on_step = {}) const {
    HeightMap prev_heights;  // the previous step's, for the matching even when maps are not kept
    int tracks = 0;
    return loop(
        world,
        [&](const Observation& obs, int step, const ExplorationStep* prev) {
          // Segment, track, then estimate with one seed per track: an object whose view did not
          // change gets exactly the same estimate as before.
          ExplorationStep rec;
          rec.index = step;
          rec.estimates = segment(obs);
          rec.heights = MapBuilder{settings.map}.heights(obs, rec.estimates, settings.threads);
          const std::vector<int> match = prev ? match_objects(prev_heights, prev->estimates, rec.heights, rec.estimates,
                                                              settings.match_iou, settings.match_distance)
                                              : std::vector<int>(rec.estimates.size(), -1);
          for (std::size_t i = 0; i < rec.estimates.size(); ++i)
            rec.tracks.push_back(match[i] >= 0 ? prev->tracks[static_cast<std::size_t>(match[i])] : tracks++);
          std::vector<std::uint64_t> keys(rec.tracks.begin(), rec.tracks.end());
          complete(rec.estimates, keys, obs);
          rec.uncertainty = MapBuilder{settings.map}.uncertainty(rec.estimates, rec.heights, settings.threads);
          rec.object_uncertainty = rec.uncertainty.object_means();
          prev_heights = rec.heights;
          return rec;
        },
        std::forward<OnStep>(on_step));
  }

  /// The loop of run() around any perception: `perceive(obs, step, prev)` returns the step with
  /// its estimates, tracks (ids stable across steps), maps and object means (`prev`: the previous
  /// step, or null). The loop counts pushes per track, chooses (steps 6-7), sends the push to the
  /// world and records the step. MemoryExplorer runs it with its own perception.
  template <World W, class Perceive, class OnStep>
  ExplorationResult loop(W& world, Perceive&& perceive, OnStep&& on_step) const {
    settings.budget.validate();
    ExplorationResult result;
    std::map<int, int> track_pushes;
    std::vector<Push> failed;  // pushes the world did not execute
    const ExplorationStep* prev = nullptr;
    for (int step = 0;; ++step) {
      ExplorationStep rec = perceive(world.observe(), step, prev);
      CLUTTEREST_CHECK(rec.tracks.size() == rec.estimates.size(), "explorer: perception gave no track per estimate");
      rec.push_counts.assign(rec.estimates.size(), 0);
      for (std::size_t i = 0; i < rec.tracks.size(); ++i) rec.push_counts[i] = track_pushes[rec.tracks[i]];
      choose(rec, result.pushes, failed);
      if (rec.stop == StopReason::none) {
        rec.outcome = world.execute(*rec.push);
        ++result.pushes;
        if (rec.outcome->status == PushStatus::executed) {
          ++result.executed;
        } else {
          // Both the candidate as the strategy proposed it and the push the checker sent.
          failed.push_back(rec.candidates[rec.checks.size() - 1]);
          failed.push_back(*rec.push);
        }
        if (rec.push->object >= 0) ++track_pushes[rec.tracks[static_cast<std::size_t>(rec.push->object)]];
      }
      if (!settings.keep_maps) {
        const MapGrid grid = rec.heights.grid;
        rec.heights = HeightMap{};
        rec.heights.grid = grid;
        rec.uncertainty.uncertainty = Image<float>();
        rec.uncertainty.owner = Image<std::uint16_t>();
      }
      const StopReason stop = rec.stop;
      result.steps.push_back(std::move(rec));
      prev = &result.steps.back();
      on_step(result.steps.back());
      if (stop != StopReason::none) {
        result.stop = stop;
        return result;
      }
    }
  }
};

}  // namespace clutterest
