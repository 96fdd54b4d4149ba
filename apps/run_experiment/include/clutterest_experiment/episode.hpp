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
//   stop_step(record, threshold, total)  (policies.hpp)
//     the step at which the same run would have stopped with a higher uncertainty threshold or a
//     smaller total push budget (exact, see "Prefix rule" below), so one run at the lowest
//     threshold gives every threshold and every push budget.
//     With EpisodeSettings::viewer_dir set it also writes the episode's viewer page.
//   outcome_at(record, threshold, total)
//     per-object CD before (step 0 = the first observation's estimate, i.e. Baseline) and after
//     (the step where that run stops), and the number of motions.
//
// Matching estimates to true objects uses the ground truth (evaluation may, the estimator may
// not): the observation's mask id k + 1 is true object k (BulletWorld's convention), and an
// estimate covers the object whose mask id it was built from. When a wrapper replaces the masks
// with segments computed from depth alone (clutterest_app::SegmentingWorld), its per-view map
// from segment to true object (IoU >= 0.5, one-to-one) says which object an estimate covers; a
// segment that matches none is part of the scene's estimate but no object's (eval/scoring.hpp).
//
// Every object on the table when the episode starts is evaluated, visible or not (T of
// Eq. (10)); `visible_at_start` marks those with an estimate in the first view, so that means
// over them alone show that no reduction comes from the penalty.

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "clutterest_experiment/policies.hpp"

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/eval/scoring.hpp"
#include "clutterest/eval/segmentation.hpp"
#include "clutterest/explore/explorer.hpp"
#include "clutterest/geometry/chamfer.hpp"
#include "clutterest/geometry/sampling.hpp"
#include "clutterest/sensing/camera.hpp"
#include "clutterest/sensing/rasterizer.hpp"
#include "clutterest_experiment/records.hpp"
#include "clutterest_app/viewer.hpp"

namespace clutterest_experiment {

namespace detail {
/// Objects whose pose changed by more than 5 mm or 5 degrees between two snapshots.
inline int moved_objects(const std::vector<Pose>& a, const std::vector<Pose>& b) {
  int moved = 0;
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) {
    const float dt = (a[k].translation() - b[k].translation()).norm();
    const float da = Eigen::AngleAxisf(a[k].linear().transpose() * b[k].linear()).angle();
    moved += dt > 0.005f || da > 5.0f * 3.14159265f / 180.0f;
  }
  return moved;
}

/// What a world that replaced the masks (SegmentingWorld, run_sweep.cpp's SeenWorld) knows of
/// them, per view: segment id -> true object id + 1 (0 = none), and the segmentation's scores;
/// both null for the renderer's masks.
struct SegmentedViews {
  const std::vector<std::vector<int>>* objects = nullptr;
  const std::vector<clutterest::SegmentationScore>* scores = nullptr;
};
template <class W>
SegmentedViews segmented_views(const W& w) {
  if constexpr (requires {
                  w.segment_objects();
                  w.segment_scores();
                })
    return {w.segment_objects(), w.segment_scores()};
  else
    return {};
}
}  // namespace detail

/// The true object (0-based) that estimate `instance` covers in view `s`, or -1: instance - 1
/// with the renderer's masks, else through `segments` (detail::segmented_views).
int true_object(const std::vector<std::vector<int>>* segments, std::size_t s, int instance, int num_objects);

/// Scores a recorded exploration against the truth snapshots (one per step) with `scorer`
/// (eval/scoring.hpp); `poses[s][k]` is object k's pose at step s, `off[s][k]` whether it has left
/// the table, `visible[s][k]` its visible fraction (may be empty); `segments` as in true_object
/// (an estimate of a segment without an object counts as the scene's points only).
void score_steps(const clutterest::ExplorationResult& result, const clutterest::SceneScorer& scorer,
                 const std::vector<std::vector<Pose>>& poses, const std::vector<std::vector<std::uint8_t>>& off,
                 const std::vector<std::vector<double>>& visible, EpisodeRecord& rec,
                 const std::vector<std::vector<int>>* segments = nullptr);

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
    const clutterest::RenderedFrame f = clutterest::render(camera, {clutterest::transformed(m.mesh, pose)}, {}, rs);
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
    const Cloud est_n =
        clutterest::resample(c, settings.truth_points,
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
  const double c0 = clutterest_app::thread_cpu_seconds();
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
        m.mesh, settings.truth_points,
        clutterest::derive_seed(settings.truth_seed ^ 0xf100full, static_cast<std::uint64_t>(k)),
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

  clutterest_app::RecordingWorld<W> rw{world};
  rw.measure_visibility = settings.visibility;
  std::vector<std::vector<clutterest::Vec3>> paths;  // per step, for the viewer: the pusher's sweep
  const clutterest::ExplorationResult result =
      settings.viewer_dir.empty() ? explorer.run(rw) : explorer.run(rw, [&](const clutterest::ExplorationStep& st) {
        std::vector<clutterest::Vec3> path;
        if constexpr (requires { world.last_push().tip_trajectory; })
          if (st.push && st.outcome)
            path = clutterest_app::sweep_path(world.last_push().tip_trajectory, st.push->start.z());
        paths.push_back(std::move(path));
      });
  rec.physics_seconds = rw.execute_seconds;
  rec.render_seconds = rw.observe_seconds;

  const detail::SegmentedViews views = detail::segmented_views(world);
  const std::vector<std::vector<int>>* segments = views.objects;
  rec.steps.resize(result.steps.size());
  if (const auto* seg = views.scores) {
    CLUTTEREST_CHECK(seg->size() == result.steps.size(), "run_episode: one segmentation score per view expected");
    for (std::size_t s = 0; s < rec.steps.size(); ++s) {
      const clutterest::SegmentationScore& g = (*seg)[s];
      rec.steps[s].segments = g.predictions;
      rec.steps[s].unmatched = g.predictions - g.true_positives;
      rec.steps[s].over_segmented = g.over_segmented;
      rec.steps[s].under_segmented = g.under_segmented;
    }
  }
  int push_index = 0;
  for (std::size_t s = 0; s < result.steps.size(); ++s) {
    const clutterest::ExplorationStep& st = result.steps[s];
    StepRecord& sr = rec.steps[s];
    sr.means = st.object_uncertainty;
    sr.pushable.resize(st.estimates.size());
    for (std::size_t e = 0; e < st.estimates.size(); ++e) {
      sr.pushable[e] =
          st.push_counts[e] < explorer.settings.budget.per_object && !st.uncertainty.objects[e].empty() ? 1 : 0;
    }
    sr.candidates = static_cast<int>(st.candidates.size());
    sr.stop = clutterest::to_string(st.stop);
    if (st.push) {
      sr.push = *st.push;
      sr.accepted = static_cast<int>(st.checks.size()) - 1;
      sr.status = st.outcome ? clutterest::to_string(st.outcome->status) : "";
      sr.pushed_off = rw.pushed_off.at(static_cast<std::size_t>(push_index++));
      if (!st.checks.empty() && st.checks.back().feasible) sr.shift = st.checks.back().shifted;
      const int e = st.push->object;
      if (e >= 0 && static_cast<std::size_t>(e) < st.estimates.size()) {
        const std::size_t es = static_cast<std::size_t>(e);
        sr.target = true_object(segments, s, st.estimates[es].instance, n);
        for (std::size_t j = 0; j < st.object_uncertainty.size(); ++j)
          sr.mean_ties += j != es && sr.pushable[j] && st.object_uncertainty[j] == st.object_uncertainty[es];
        const clutterest::ObjectFootprint& fp = st.uncertainty.objects.at(es);
        for (float u : fp.uncertainty) sr.max_ties += u == fp.max, sr.min_ties += u == fp.min;
      }
      if (s + 1 < rw.poses.size()) sr.moved = detail::moved_objects(rw.poses[s], rw.poses[s + 1]);
    }
  }
  score_steps(result, scorer, rw.poses, rw.off, rw.visible, rec, segments);
  if (!settings.viewer_dir.empty()) {  // docs/viewer.md; estimate e covers object instance - 1
    clutterest_app::ViewerEpisode view;
    view.title = settings.viewer_title;
    view.steps = result.steps;
    for (int k = 0; k < n; ++k) {
      const std::size_t ks = static_cast<std::size_t>(k);
      clutterest_app::ViewerObject obj{k, rec.names[ks], meshes[ks]};
      if (rec.evaluated[ks])
        obj.cd_before = rec.steps.front().objects[ks].cd, obj.cd_after = rec.steps.back().objects[ks].cd;
      view.objects.push_back(std::move(obj));
    }
    view.poses = rw.poses;
    view.off = rw.off;
    view.visible = rw.visible;
    if (paths.size() == result.steps.size()) view.paths = std::move(paths);
    clutterest_app::ViewerSettings vs;
    vs.file_name = settings.viewer_name;
    const clutterest_app::ViewerFiles files = clutterest_app::write_viewer(settings.viewer_dir, view, vs);
    if (!files.warning.empty()) std::fprintf(stderr, "%s\n", files.warning.c_str());
  }
  rec.wall_seconds = detail::seconds_since(t0);
  rec.cpu_seconds = clutterest_app::thread_cpu_seconds() - c0;
  return rec;
}

}  // namespace clutterest_experiment
