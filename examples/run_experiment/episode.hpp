#pragma once
// One experiment episode (the paper's Sec. IV): one scene, one interaction method, evaluated
// against the simulator's ground truth after every observation.
//
//   run_episode(explorer, world, settings)
//     runs explorer.run(world) through a recording wrapper that snapshots the true object poses
//     and every object's visible fraction (eval/occlusion.hpp) at every observe(), then scores
//     every step with the library's one scoring rule (eval/scoring.hpp): per true object the
//     Chamfer distance of the estimate that covers it in that view, the missing-object penalty
//     when none does, the step-0 value once it is off the table; plus the scene CD.
//   stop_step(record, threshold, total)
//     the step at which the same run would have stopped with a higher uncertainty threshold or a
//     smaller total push budget (exact, see "Prefix rule" below), so one run at the lowest
//     threshold gives every threshold and every push budget.
//   outcome_at(record, threshold, total)
//     per-object CD before (step 0 = the first observation's estimate, i.e. Baseline) and after
//     (the step where that run stops), and the number of motions.
//
// Matching estimates to true objects uses the ground truth (evaluation may, the estimator may
// not): the observation's mask id k + 1 is true object k (BulletWorld's convention), and an
// estimate covers the object whose mask id it was built from.
//
// Every object on the table when the episode starts is evaluated, visible or not (T of
// Eq. (10)); `visible_at_start` marks those with an estimate in the first view, so that means
// over them alone show that no reduction comes from the penalty.
//
// Prefix rule. The estimators are seeded by step and object index, and the world is deterministic,
// so two runs that make the same decisions up to step s are identical up to step s. With a higher
// threshold t (or a smaller total budget) a run makes the same decision as the recorded one at
// every step until it stops, where it stops if
//   - every object's mean uncertainty is below t (all_certain), or the step index reaches the total
//     budget (total_budget), or the recorded run stopped there;
//   - for strategies whose candidate list is filtered by the threshold (UncertaintyGuidedPush: the
//     uncertain objects sorted by decreasing mean, so the list at t is a prefix of the list at the
//     lower threshold): the executed candidate was not within that prefix (the run at t had no
//     such candidate: no_feasible_push / no_candidates).
// Strategies whose candidates depend on the threshold in any other way (RandomPush with
// only_uncertain) are ThresholdRule::dependent: run them once per threshold.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <ctime>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/explore/explorer.hpp"
#include "clutterest/explore/world.hpp"
#include "clutterest/eval/occlusion.hpp"
#include "clutterest/eval/scoring.hpp"
#include "clutterest/geometry/chamfer.hpp"
#include "clutterest/geometry/sampling.hpp"
#include "clutterest/interaction/strategy.hpp"
#include "clutterest/objects/object_model.hpp"
#include "clutterest/sensing/camera.hpp"
#include "clutterest/sensing/rasterizer.hpp"

namespace clutterest_experiment {

using clutterest::Cloud;
using clutterest::Pose;

/// A World that also tells the truth: object models, poses and who left the table.
template <class W>
concept GroundTruthWorld = clutterest::World<W> && requires(const W w, int i) {
  { w.num_objects() } -> std::convertible_to<int>;
  { w.model(i) } -> std::convertible_to<const clutterest::ObjectModel&>;
  { w.pose(i) } -> std::convertible_to<Pose>;
  { w.off_table(i) } -> std::convertible_to<bool>;
};

/// How a strategy's choices depend on the stop rule's threshold (see "Prefix rule").
enum class ThresholdRule {
  independent,    ///< candidates ignore the threshold (RandomPush, ExposurePush)
  sorted_prefix,  ///< uncertain objects by decreasing mean (UncertaintyGuidedPush)
  dependent,      ///< anything else: one run per threshold
};

inline const char* to_string(ThresholdRule r) {
  switch (r) {
    case ThresholdRule::independent: return "independent";
    case ThresholdRule::sorted_prefix: return "sorted_prefix";
    case ThresholdRule::dependent: return "dependent";
  }
  return "unknown";
}

struct EpisodeSettings {
  Eigen::Index truth_points = 16384; ///< points sampled on each true mesh (estimates resampled to it)
  std::uint64_t truth_seed = 0;      ///< object k's samples: derive_seed(truth_seed, k)
  double missing_cap = 0.10;         ///< m: see ScoringSettings
  double better_tolerance = 1e-4;    ///< m: see ScoringSettings
  bool visibility = true;            ///< measure every object's visible fraction at every step
  ThresholdRule rule = ThresholdRule::independent;
  int chamfer_threads = 1;
};

/// One true object at one step.
struct ObjectStep {
  double cd = std::numeric_limits<double>::quiet_NaN();     ///< m, chamfer mean (or the penalty)
  double cd_sq = std::numeric_limits<double>::quiet_NaN();  ///< m^2, chamfer mean squared
  bool visible = false;    ///< an estimate covers it in this observation
  bool off_table = false;  ///< it has left the table (scores its step-0 CD)
  clutterest::ScoreState state = clutterest::ScoreState::missing;
  double visible_fraction = std::numeric_limits<double>::quiet_NaN();  ///< eval/occlusion.hpp
  float uncertainty = std::numeric_limits<float>::quiet_NaN();  ///< its estimate's mean (visible only)
};

/// One perception-action cycle, reduced to what evaluation and the prefix rule need.
struct StepRecord {
  std::vector<ObjectStep> objects;  ///< one per true object
  std::vector<float> means;         ///< per estimate: mean uncertainty (Eq. (8), stop rule)
  std::vector<std::uint8_t> pushable;  ///< per estimate: budget left and a non-empty footprint
  int accepted = -1;                ///< index of the executed candidate in the ranked list
  int candidates = 0;               ///< length of the ranked list
  std::string stop = "none";        ///< the recorded run's stop reason at this step
  std::optional<clutterest::Push> push;  ///< the push sent (after the feasibility check)
  std::string status;               ///< the world's outcome ("" when no push)
  int pushed_off = 0;               ///< objects that left the table during this push
  double scene_cd = std::numeric_limits<double>::quiet_NaN();  ///< m: all estimates vs all truth
  double scene_cd_sq = std::numeric_limits<double>::quiet_NaN();
};

struct EpisodeRecord {
  std::string method;
  float threshold = 0.15f;  ///< the recorded run's threshold
  int total = 10;           ///< the recorded run's total push budget
  ThresholdRule rule = ThresholdRule::independent;
  std::vector<std::string> names, categories;  ///< per true object
  std::vector<std::uint8_t> evaluated;         ///< per true object: on the table at step 0
  std::vector<std::uint8_t> visible_at_start;  ///< per true object: estimated in the first view
  std::vector<double> floor_cd, floor_cd_sq;   ///< per true object: the oracle floor (eval/scoring.hpp)
  std::vector<StepRecord> steps;
  /// Per true object: the estimator's CD when the object is alone on the table at its starting
  /// pose (isolated_scores; empty when not computed): the best a single-view estimator could do
  /// if the pushes separated everything perfectly.
  std::vector<double> isolated_cd, isolated_cd_sq;
  double wall_seconds = 0.0;
  double cpu_seconds = 0.0;      ///< CPU time of the episode's thread (scene generation excluded)
  double physics_seconds = 0.0;  ///< CPU time inside world.execute()
  double render_seconds = 0.0;   ///< CPU time inside world.observe()

  int num_objects() const { return static_cast<int>(names.size()); }
  int num_evaluated() const {
    return static_cast<int>(std::count(evaluated.begin(), evaluated.end(), std::uint8_t{1}));
  }
};

namespace detail {

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// CPU time of the calling thread (an episode runs on one thread): robust on a loaded machine.
inline double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Forwards to a world and snapshots the truth at every observe().
template <GroundTruthWorld W>
struct RecordingWorld {
  explicit RecordingWorld(W& w) : world(w) {}
  W& world;
  std::vector<std::vector<Pose>> poses;
  std::vector<std::vector<std::uint8_t>> off;
  std::vector<std::vector<double>> visible;  ///< per observation: visible fraction per object
  bool measure_visibility = true;
  std::vector<int> pushed_off;
  double physics = 0.0, render = 0.0;

  clutterest::Observation observe() {
    const int n = world.num_objects();
    std::vector<Pose> p(static_cast<std::size_t>(n));
    std::vector<std::uint8_t> o(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      p[static_cast<std::size_t>(k)] = world.pose(k);
      o[static_cast<std::size_t>(k)] = world.off_table(k) ? 1 : 0;
    }
    poses.push_back(std::move(p));
    off.push_back(std::move(o));
    const double t0 = thread_cpu_seconds();
    clutterest::Observation obs = world.observe();
    render += thread_cpu_seconds() - t0;
    std::vector<double> vis(static_cast<std::size_t>(n), std::numeric_limits<double>::quiet_NaN());
    if (measure_visibility) {
      std::vector<clutterest::TriangleMesh> meshes(static_cast<std::size_t>(n));
      for (int k = 0; k < n; ++k) {
        if (!off.back()[static_cast<std::size_t>(k)]) {
          meshes[static_cast<std::size_t>(k)] =
              clutterest::transformed(world.model(k).mesh, poses.back()[static_cast<std::size_t>(k)]);
        }
      }
      vis = clutterest::visible_fractions(obs.camera, meshes, obs.mask);
    }
    visible.push_back(std::move(vis));
    return obs;
  }
  clutterest::PushOutcome execute(const clutterest::Push& push) {
    const double t0 = thread_cpu_seconds();
    clutterest::PushOutcome out = world.execute(push);
    physics += thread_cpu_seconds() - t0;
    pushed_off.push_back(out.objects_off_table);
    return out;
  }
};

}  // namespace detail

/// Scores a recorded exploration against the truth snapshots (one per step) with `scorer`
/// (eval/scoring.hpp); `poses[s][k]` is object k's pose at step s, `off[s][k]` whether it has left
/// the table, `visible[s][k]` its visible fraction (may be empty).
inline void score_steps(const clutterest::ExplorationResult& result, const clutterest::SceneScorer& scorer,
                        const std::vector<std::vector<Pose>>& poses,
                        const std::vector<std::vector<std::uint8_t>>& off,
                        const std::vector<std::vector<double>>& visible, EpisodeRecord& rec) {
  const std::size_t n = scorer.num_objects();
  CLUTTEREST_CHECK(poses.size() == result.steps.size() && off.size() == result.steps.size(),
                   "score_steps: need one truth snapshot per step (" +
                       std::to_string(result.steps.size()) + " steps, " +
                       std::to_string(poses.size()) + " snapshots)");
  rec.evaluated.assign(n, 0);
  rec.visible_at_start.assign(n, 0);
  clutterest::StepScore first;
  for (std::size_t s = 0; s < result.steps.size(); ++s) {
    const clutterest::ExplorationStep& st = result.steps[s];
    CLUTTEREST_CHECK(poses[s].size() == n && off[s].size() == n,
                     "score_steps: truth snapshot " + std::to_string(s) + " has " +
                         std::to_string(poses[s].size()) + " objects, expected " + std::to_string(n));
    StepRecord& sr = rec.steps[s];
    sr.objects.assign(n, ObjectStep{});
    std::vector<const Cloud*> est(n, nullptr);
    for (std::size_t e = 0; e < st.estimates.size(); ++e) {
      const int k = st.estimates[e].instance - 1;
      if (k < 0 || static_cast<std::size_t>(k) >= n) continue;
      const clutterest::ObjectEstimate& oe = st.estimates[e];
      est[static_cast<std::size_t>(k)] = oe.shape.points.cols() > 0 ? &oe.shape.points : &oe.partial;
      sr.objects[static_cast<std::size_t>(k)].visible = true;
      sr.objects[static_cast<std::size_t>(k)].uncertainty = st.object_uncertainty[e];
    }
    const clutterest::StepScore score = scorer.score(est, poses[s], off[s], s == 0 ? nullptr : &first);
    sr.scene_cd = score.scene_cd;
    sr.scene_cd_sq = score.scene_cd_sq;
    for (std::size_t k = 0; k < n; ++k) {
      ObjectStep& o = sr.objects[k];
      o.off_table = off[s][k] != 0;
      o.state = score.objects[k].state;
      if (s < visible.size() && k < visible[s].size()) o.visible_fraction = visible[s][k];
      if (s == 0) {
        rec.evaluated[k] = o.off_table ? 0 : 1;
        rec.visible_at_start[k] = o.visible ? 1 : 0;
      }
      if (!rec.evaluated[k]) continue;
      o.cd = score.objects[k].cd;
      o.cd_sq = score.objects[k].cd_sq;
    }
    if (s == 0) first = score;
  }
}

/// Per object (on the table): renders it alone at its current pose with `camera`, estimates it
/// with `estimate(observation) -> std::vector<ObjectEstimate>` and scores the estimate against its
/// true surface (NaN when off the table or not visible alone). Samples as in run_episode.
template <GroundTruthWorld W, class EstimateFn>
void isolated_scores(const W& world, const clutterest::Camera& camera, EstimateFn&& estimate,
                     const EpisodeSettings& settings, std::vector<double>& cd, std::vector<double>& cd_sq) {
  const int n = world.num_objects();
  cd.assign(static_cast<std::size_t>(n), std::numeric_limits<double>::quiet_NaN());
  cd_sq = cd;
  clutterest::RenderSettings rs;
  rs.render_table = true;
  for (int k = 0; k < n; ++k) {
    if (world.off_table(k)) continue;
    const clutterest::ObjectModel& m = world.model(k);
    const Pose pose = world.pose(k);
    const clutterest::RenderedFrame f =
        clutterest::render(camera, {clutterest::transformed(m.mesh, pose)}, {}, rs);
    clutterest::Observation obs;
    obs.camera = camera;
    obs.depth = f.depth;
    obs.mask = f.mask;  // id 1
    const std::vector<clutterest::ObjectEstimate> est = estimate(obs);
    if (est.empty()) continue;
    const Cloud& c = est.front().shape.points.cols() > 0 ? est.front().shape.points : est.front().partial;
    const Cloud truth = clutterest::transform(
        pose, clutterest::sample_surface(m.mesh, settings.truth_points,
                                         clutterest::derive_seed(settings.truth_seed, static_cast<std::uint64_t>(k))));
    const Cloud est_n = clutterest::resample(c, settings.truth_points,
                                             clutterest::derive_seed(settings.truth_seed ^ 0x150ull, static_cast<std::uint64_t>(k)));
    const clutterest::ChamferResult r = clutterest::chamfer_distance(est_n, truth, settings.chamfer_threads);
    cd[static_cast<std::size_t>(k)] = r.mean;
    cd_sq[static_cast<std::size_t>(k)] = r.mean_squared;
  }
}

/// Runs one episode: `explorer.run(world)` with truth snapshots, then per-step scores.
template <class Explorer, GroundTruthWorld W>
EpisodeRecord run_episode(const Explorer& explorer, W& world, const EpisodeSettings& settings,
                          const std::string& method = "") {
  CLUTTEREST_CHECK(settings.truth_points >= 1, "run_episode: truth_points must be >= 1");
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = detail::thread_cpu_seconds();
  EpisodeRecord rec;
  rec.method = method;
  rec.threshold = explorer.settings.budget.threshold;
  rec.total = explorer.settings.budget.total;
  rec.rule = settings.rule;
  const int n = world.num_objects();
  std::vector<clutterest::TriangleMesh> meshes;
  for (int k = 0; k < n; ++k) {
    const clutterest::ObjectModel& m = world.model(k);
    rec.names.push_back(m.name);
    rec.categories.push_back(m.category);
    meshes.push_back(m.mesh);
    const clutterest::ChamferResult f = clutterest::oracle_floor(
        m.mesh, settings.truth_points, clutterest::derive_seed(settings.truth_seed ^ 0xf100full, static_cast<std::uint64_t>(k)),
        settings.chamfer_threads);
    rec.floor_cd.push_back(f.mean);
    rec.floor_cd_sq.push_back(f.mean_squared);
  }
  clutterest::ScoringSettings ss;
  ss.points = settings.truth_points;
  ss.seed = settings.truth_seed;
  ss.missing_cap = settings.missing_cap;
  ss.better_tolerance = settings.better_tolerance;
  ss.threads = settings.chamfer_threads;
  const clutterest::SceneScorer scorer(meshes, ss);

  detail::RecordingWorld<W> rw{world};
  rw.measure_visibility = settings.visibility;
  const clutterest::ExplorationResult result = explorer.run(rw);
  rec.physics_seconds = rw.physics;
  rec.render_seconds = rw.render;

  rec.steps.resize(result.steps.size());
  int push_index = 0;
  for (std::size_t s = 0; s < result.steps.size(); ++s) {
    const clutterest::ExplorationStep& st = result.steps[s];
    StepRecord& sr = rec.steps[s];
    sr.means = st.object_uncertainty;
    sr.pushable.resize(st.estimates.size());
    for (std::size_t e = 0; e < st.estimates.size(); ++e) {
      sr.pushable[e] = st.push_counts[e] < explorer.settings.budget.per_object &&
                               !st.uncertainty.objects[e].empty()
                           ? 1
                           : 0;
    }
    sr.candidates = static_cast<int>(st.candidates.size());
    sr.stop = clutterest::to_string(st.stop);
    if (st.push) {
      sr.push = *st.push;
      sr.accepted = static_cast<int>(st.checks.size()) - 1;
      sr.status = st.outcome ? clutterest::to_string(st.outcome->status) : "";
      sr.pushed_off = rw.pushed_off.at(static_cast<std::size_t>(push_index++));
    }
  }
  score_steps(result, scorer, rw.poses, rw.off, rw.visible, rec);
  rec.wall_seconds = detail::seconds_since(t0);
  rec.cpu_seconds = detail::thread_cpu_seconds() - c0;
  return rec;
}

/// The step at which the recorded run would have stopped with `threshold` (>= the recorded one)
/// and a total budget `total` (<= the recorded one); see "Prefix rule" in the file comment.
inline int stop_step(const EpisodeRecord& rec, float threshold, int total) {
  CLUTTEREST_CHECK(!rec.steps.empty(), "stop_step: the episode has no steps");
  CLUTTEREST_CHECK(rec.rule != ThresholdRule::dependent || threshold == rec.threshold,
                   "stop_step: method '" + rec.method +
                       "' depends on the threshold; it was recorded at " +
                       std::to_string(rec.threshold) + ", not " + std::to_string(threshold));
  CLUTTEREST_CHECK(threshold >= rec.threshold,
                   "stop_step: threshold " + std::to_string(threshold) +
                       " is below the recorded run's " + std::to_string(rec.threshold));
  CLUTTEREST_CHECK(total >= 0 && total <= rec.total,
                   "stop_step: total budget " + std::to_string(total) + " is outside [0, " +
                       std::to_string(rec.total) + "]");
  const int last = static_cast<int>(rec.steps.size()) - 1;
  for (int j = 0; j < last; ++j) {
    const StepRecord& s = rec.steps[static_cast<std::size_t>(j)];
    if (s.means.empty()) return j;
    if (std::all_of(s.means.begin(), s.means.end(), [&](float m) { return m < threshold; })) return j;
    if (j >= total) return j;
    if (!s.push) return j;
    if (rec.rule == ThresholdRule::sorted_prefix) {
      int n_t = 0;
      for (std::size_t e = 0; e < s.means.size(); ++e) n_t += s.pushable[e] && s.means[e] >= threshold;
      if (s.accepted >= n_t) return j;
    }
  }
  return last;
}

/// Per evaluated object: CD before (step 0) and after (the stop step), and the motions.
struct Outcome {
  std::vector<double> before, after, before_sq, after_sq;  ///< per evaluated object
  std::vector<double> isolated;  ///< per evaluated object (NaN when not computed)
  std::vector<double> floor;     ///< per evaluated object: the oracle floor (m)
  std::vector<std::uint8_t> visible_start;  ///< per evaluated object: estimated in the first view
  std::vector<int> objects;  ///< their true-object indices
  int stop = 0;              ///< the stop step
  int motions = 0;           ///< pushes sent to the world (= stop)
  int executed = 0;          ///< of which the world executed
  int off_table = 0;         ///< evaluated objects off the table at the stop step
};

inline Outcome outcome_at(const EpisodeRecord& rec, float threshold, int total) {
  Outcome o;
  o.stop = stop_step(rec, threshold, total);
  o.motions = o.stop;
  const StepRecord& first = rec.steps.front();
  const StepRecord& end = rec.steps[static_cast<std::size_t>(o.stop)];
  for (int j = 0; j < o.stop; ++j) o.executed += rec.steps[static_cast<std::size_t>(j)].status == "executed";
  for (int k = 0; k < rec.num_objects(); ++k) {
    if (!rec.evaluated[static_cast<std::size_t>(k)]) continue;
    const ObjectStep& b = first.objects[static_cast<std::size_t>(k)];
    const ObjectStep& a = end.objects[static_cast<std::size_t>(k)];
    o.objects.push_back(k);
    o.before.push_back(b.cd);
    o.after.push_back(a.cd);
    o.before_sq.push_back(b.cd_sq);
    o.after_sq.push_back(a.cd_sq);
    o.isolated.push_back(rec.isolated_cd.empty() ? std::numeric_limits<double>::quiet_NaN()
                                                 : rec.isolated_cd[static_cast<std::size_t>(k)]);
    o.floor.push_back(rec.floor_cd.empty() ? std::numeric_limits<double>::quiet_NaN()
                                           : rec.floor_cd[static_cast<std::size_t>(k)]);
    o.visible_start.push_back(rec.visible_at_start.empty() ? 1 : rec.visible_at_start[static_cast<std::size_t>(k)]);
    o.off_table += a.off_table;
  }
  return o;
}

}  // namespace clutterest_experiment
