#include "report.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "clutterest/eval/occlusion.hpp"
#include "clutterest/eval/scoring.hpp"
#include "clutterest/geometry/chamfer.hpp"
#include "clutterest/pcl/io.hpp"
#include "clutterest_app/atomic_file.hpp"
#include "clutterest_app/estimators.hpp"
#include "clutterest_app/json.hpp"
#include "clutterest_app/viewer.hpp"

namespace ur5_push_loop {

using namespace clutterest;
using namespace clutterest_app;

namespace {

/// The true object (0-based) of estimate instance `id` at step s, or -1.
int object_of(const LoopRun& run, std::size_t s, int id) {
  if (!run.object_of_segment) return id - 1;
  const std::vector<int>& to = run.object_of_segment->at(s);
  return id >= 0 && static_cast<std::size_t>(id) < to.size() ? to[static_cast<std::size_t>(id)] - 1 : -1;
}

/// Per true object: the estimate built from its mask id (k + 1), or -1.
std::vector<int> estimate_of_object(const LoopRun& run, std::size_t s, int n) {
  const ExplorationStep& step = run.result.steps[s];
  std::vector<int> idx(static_cast<std::size_t>(n), -1);
  for (std::size_t e = 0; e < step.estimates.size(); ++e) {
    const int k = object_of(run, s, step.estimates[e].instance);
    if (k >= 0 && k < n) idx[static_cast<std::size_t>(k)] = static_cast<int>(e);
  }
  return idx;
}

double mean_of(const std::vector<double>& v) {
  double a = 0.0;
  for (double x : v) a += x;
  return v.empty() ? std::nan("") : a / static_cast<double>(v.size());
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

/// The scoring of the run (the paper's Sec. IV; the library's scoring rule, eval/scoring.hpp).
struct Evaluation {
  int n = 0;                 ///< objects in the world
  std::size_t last_obs = 0;  ///< the last observation's index
  ScoringSettings scoring;
  StepScore score0, score1;          ///< at the first and the last observation
  std::vector<int> estimate_at_end;  ///< per object: its estimate in the last step, or -1
  json objects = json::array();
  std::vector<double> before, after, before_seen, after_seen, floors;
  double mean0 = 0.0, mean1 = 0.0, better_rate = 0.0;
  OcclusionSummary vis0;
  double first_push_visible = std::nan("");  ///< the first push's object: its visible fraction at step 0
};

ScoringSettings scoring_settings(const Options& o) {
  ScoringSettings scoring;
  scoring.points = o.truth_points;
  scoring.seed = derive_seed(o.seed, 1000);
  return scoring;
}

std::vector<TriangleMesh> true_meshes(const LoopRun& run) {
  std::vector<TriangleMesh> m;
  for (int k = 0; k < run.world.num_objects(); ++k) m.push_back(run.world.model(k).mesh);
  return m;
}

// Every object on the table at step 0 is scored; an object without an estimate in a view pays
// the missing-object penalty; one pushed off the table keeps its step-0 value.
Evaluation evaluate(const LoopRun& run, const SceneScorer& scorer, const std::vector<TriangleMesh>& meshes) {
  const auto& world = run.world;
  const auto& rec = run.recording;
  const ExplorationResult& result = run.result;
  Evaluation ev;
  ev.scoring = scoring_settings(run.options);
  const int n = ev.n = world.num_objects();
  ev.last_obs = rec.poses.size() - 1;
  auto score_at = [&](std::size_t s, const StepScore* first) {
    std::vector<const Cloud*> est(static_cast<std::size_t>(n), nullptr);
    const std::vector<int> ek = estimate_of_object(run, s, n);
    for (int k = 0; k < n; ++k) {
      if (ek[static_cast<std::size_t>(k)] < 0) continue;
      const ObjectEstimate& e = result.steps[s].estimates[static_cast<std::size_t>(ek[static_cast<std::size_t>(k)])];
      est[static_cast<std::size_t>(k)] = e.shape.points.cols() > 0 ? &e.shape.points : &e.partial;
    }
    std::vector<const Cloud*> unmatched;  // segments no object matches: still part of the scene
    for (const ObjectEstimate& e : result.steps[s].estimates) {
      const int k = object_of(run, s, e.instance);
      if (k < 0 || k >= n) unmatched.push_back(e.shape.points.cols() > 0 ? &e.shape.points : &e.partial);
    }
    return scorer.score(est, rec.poses[s], rec.off[s], first, unmatched);
  };
  ev.score0 = score_at(0, nullptr);
  ev.score1 = score_at(ev.last_obs, &ev.score0);
  ev.estimate_at_end = estimate_of_object(run, result.steps.size() - 1, n);
  for (int k = 0; k < n; ++k) {
    const std::size_t ks = static_cast<std::size_t>(k);
    json jo = {{"object", k},
               {"name", world.model(k).name},
               {"off_table", world.off_table(k)},
               {"visible_fraction_before", rec.visible[0][ks]},
               {"visible_fraction_after", rec.visible[ev.last_obs][ks]}};
    if (rec.off[0][ks]) {
      jo["evaluated"] = false;  // off the table before the first view
      ev.objects.push_back(jo);
      continue;
    }
    const double cd0 = ev.score0.objects[ks].cd, cd1 = ev.score1.objects[ks].cd;
    ev.before.push_back(cd0);
    ev.after.push_back(cd1);
    if (ev.score0.objects[ks].state == ScoreState::estimated) {
      ev.before_seen.push_back(cd0);
      ev.after_seen.push_back(cd1);
    }
    ev.floors.push_back(oracle_floor(meshes[ks], ev.scoring.points, derive_seed(run.options.seed, 3000 + ks)).mean);
    jo["evaluated"] = true;
    jo["state_before"] = to_string(ev.score0.objects[ks].state);
    jo["state_after"] = to_string(ev.score1.objects[ks].state);
    jo["cd_before"] = cd0;
    jo["cd_after"] = cd1;
    jo["cd_floor"] = ev.floors.back();
    jo["visible_at_end"] = ev.estimate_at_end[ks] >= 0;
    ev.objects.push_back(jo);
  }
  ev.mean0 = mean_of(ev.before);
  ev.mean1 = mean_of(ev.after);
  ev.better_rate = ev.before.empty() ? 0.0 : clutterest::better_rate(ev.before, ev.after, ev.scoring.better_tolerance);
  ev.vis0 = summarize_visibility(rec.visible[0], 0.25);
  if (result.steps.front().push && result.steps.front().push->object >= 0) {
    const int k = object_of(
        run, 0, result.steps.front().estimates[static_cast<std::size_t>(result.steps.front().push->object)].instance);
    if (k >= 0 && k < n) ev.first_push_visible = rec.visible[0][static_cast<std::size_t>(k)];
  }
  return ev;
}

/// final_estimate_<k>.ply (with the uncertainty) of the objects seen at the end, truth_<k>.ply of
/// every scored object at its final pose.
void write_clouds(const LoopRun& run, const SceneScorer& scorer, const Evaluation& ev) {
  const std::string dir = run.options.out + "/";
  for (int k = 0; k < ev.n; ++k) {
    const std::size_t ks = static_cast<std::size_t>(k);
    if (run.recording.off[0][ks]) continue;
    if (ev.estimate_at_end[ks] >= 0) {
      const ObjectEstimate& latest =
          run.result.steps.back().estimates[static_cast<std::size_t>(ev.estimate_at_end[ks])];
      write_atomic(dir + "final_estimate_" + std::to_string(k) + ".ply", [&](const std::string& tmp) {
        write_ply_with_scalars(tmp, latest.shape.points, latest.fused, "uncertainty");
      });
    }
    const Cloud truth1 = transform(run.recording.poses[ev.last_obs][ks], scorer.truth_local(ks));
    write_atomic(dir + "truth_" + std::to_string(k) + ".ply", [&](const std::string& tmp) { write_ply(tmp, truth1); });
  }
}

json steps_json(const LoopRun& run) {
  const ExplorationResult& result = run.result;
  json steps = json::array();
  for (const ExplorationStep& s : result.steps) {
    json js = {{"index", s.index},
               {"objects", s.estimates.size()},
               {"object_uncertainty", s.object_uncertainty},
               {"stop", to_string(s.stop)}};
    if (s.push) {
      js["push"] = to_json(*s.push);
      if (s.push->object >= 0) js["push_track"] = s.tracks[static_cast<std::size_t>(s.push->object)];
    }
    js["tracks"] = s.tracks;
    int fallbacks = 0;  // estimates that were the shape estimator's fallback (the prism)
    for (const ObjectEstimate& e : s.estimates) fallbacks += e.shape.fallback ? 1 : 0;
    js["estimator_fallbacks"] = fallbacks;
    json refused = json::array();  // the candidates checked before the chosen one, and why they were refused
    for (const FeasibilityResult& c : s.checks)
      if (!c.feasible) refused.push_back({{"start", {c.push.start.x(), c.push.start.y()}}, {"reason", c.reason}});
    js["refused"] = refused;
    if (run.segmentation && static_cast<std::size_t>(s.index) < run.segmentation->size()) {
      const SegmentationScore& g = (*run.segmentation)[static_cast<std::size_t>(s.index)];
      js["segmentation"] = {{"segments", g.predictions},
                            {"unmatched", g.predictions - g.true_positives},
                            {"over_segmented", g.over_segmented},
                            {"under_segmented", g.under_segmented}};
    }
    if (s.outcome) {
      js["outcome"] = {{"status", to_string(s.outcome->status)},
                       {"message", s.outcome->message},
                       {"objects_off_table", s.outcome->objects_off_table}};
    }
    steps.push_back(js);
  }
  return steps;
}

double estimation_seconds(const LoopRun& run) {
  return run.loop_cpu_seconds - run.recording.observe_seconds - run.recording.execute_seconds;
}

json summary_json(const LoopRun& run, const Evaluation& ev) {
  const Options& o = run.options;
  const auto& clutter = run.clutter;
  const auto& scene = run.scene;
  const auto& rec = run.recording;
  const ExplorationResult& result = run.result;
  json summary = {{"scene",
                   {{"name", o.scene},
                    {"seed", o.seed},
                    {"objects", clutter.num_objects},
                    {"region", clutter.region},
                    {"settled", scene.settled},
                    {"objects_off_table", scene.objects_off_table},
                    {"message", scene.message}}},
                  {"settings",
                   {{"estimator", o.estimator},
                    {"model", estimator_needs_model(o.estimator) ? o.model : ""},
                    {"model_origin", o.model_origin},
                    {"strategy", o.strategy},
                    {"checker", o.checker},
                    {"fusion", o.fusion},
                    {"support", o.support},
                    {"physics", o.freeze_at_rest ? "freeze" : "islands"},
                    {"sensor", o.sensor},
                    {"segmentation", o.segmentation},
                    {"depth_filter", o.depth_filter},
                    {"depth_completion", o.depth_completion},
                    {"threshold", o.threshold},
                    {"max_pushes", o.max_pushes},
                    {"per_object", o.per_object},
                    {"depth_noise", o.depth_noise}}},
                  {"motions", result.pushes},
                  {"executed", result.executed},
                  {"stop", to_string(result.stop)},
                  {"evaluated_objects", ev.before.size()},
                  {"cd_before", ev.mean0},
                  {"cd_after", ev.mean1},
                  {"cd_before_visible_at_start", mean_of(ev.before_seen)},
                  {"cd_after_visible_at_start", mean_of(ev.after_seen)},
                  {"scene_cd_before", ev.score0.scene_cd},
                  {"scene_cd_after", ev.score1.scene_cd},
                  {"cd_floor", mean_of(ev.floors)},
                  {"better_rate", ev.better_rate},
                  {"better_tolerance", ev.scoring.better_tolerance},
                  {"visible_fraction", {{"mean", ev.vis0.mean}, {"share_below_0.25", ev.vis0.share_below}}},
                  {"first_push_visible_fraction", ev.first_push_visible},
                  {"objects", ev.objects},
                  {"steps", steps_json(run)},
                  {"timing",
                   {{"wall_seconds", run.wall_seconds},
                    {"cpu_seconds", run.cpu_seconds},
                    {"scene_cpu_seconds", scene.cpu_seconds},
                    {"observe_cpu_seconds", rec.observe_seconds},
                    {"push_cpu_seconds", rec.execute_seconds},
                    {"estimation_cpu_seconds", estimation_seconds(run)}}}};
  return summary;
}

std::string report_md(const LoopRun& run, const Evaluation& ev) {
  const Options& o = run.options;
  const auto& clutter = run.clutter;
  const auto& scene = run.scene;
  const auto& rec = run.recording;
  const ExplorationResult& result = run.result;
  std::ostringstream md;
  md << "# ur5_push_loop: " << o.scene << " scene, seed " << o.seed << "\n\n"
     << "- " << clutter.num_objects << " objects over " << clutter.region << " m x " << clutter.region << " m; "
     << (scene.settled ? "settled" : "not settled") << "; " << scene.objects_off_table << " off the table\n"
     << "- estimator " << o.estimator << (o.model_origin.empty() ? "" : " (model " + o.model + ")") << ", strategy "
     << o.strategy << ", checker " << o.checker << ", threshold " << o.threshold << "\n"
     << "- " << result.pushes << " pushes (" << result.executed << " executed), stop: " << to_string(result.stop)
     << "\n"
     << "- mean Chamfer distance of all " << ev.before.size()
     << " objects (hidden ones pay the missing-object penalty): " << fixed(ev.mean0 * 1000, 2) << " mm before, "
     << fixed(ev.mean1 * 1000, 2) << " mm after (floor " << fixed(mean_of(ev.floors) * 1000, 2) << " mm); better rate "
     << fixed(ev.better_rate * 100, 1) << " %\n"
     << "- the " << ev.before_seen.size()
     << " objects visible at the start: " << fixed(mean_of(ev.before_seen) * 1000, 2) << " mm before, "
     << fixed(mean_of(ev.after_seen) * 1000, 2) << " mm after; scene CD " << fixed(ev.score0.scene_cd * 1000, 2)
     << " -> " << fixed(ev.score1.scene_cd * 1000, 2) << " mm\n"
     << "- occlusion at the start: mean visible fraction " << fixed(ev.vis0.mean, 2) << ", "
     << fixed(ev.vis0.share_below * 100, 0) << " % of the objects below 0.25 visible; "
     << (std::isfinite(ev.first_push_visible)
             ? "first push on an object " + fixed(ev.first_push_visible, 2) + " visible"
             : std::string("no push made"))
     << "\n"
     << "- time: " << fixed(run.wall_seconds, 1) << " s wall, " << fixed(run.cpu_seconds, 1) << " s CPU (scene "
     << fixed(scene.cpu_seconds, 1) << ", rendering " << fixed(rec.observe_seconds, 2) << ", pushing "
     << fixed(rec.execute_seconds, 1) << ", estimation " << fixed(estimation_seconds(run), 1) << ")\n\n"
     << "| step | objects | max uncertainty | push | outcome |\n|---|---|---|---|---|\n";
  for (const ExplorationStep& s : result.steps) {
    float umax = 0.0f;
    for (float u : s.object_uncertainty) umax = std::max(umax, u);
    md << "| " << s.index << " | " << s.estimates.size() << " | " << fixed(umax, 3) << " | ";
    if (s.push) {
      md << "track " << (s.push->object >= 0 ? s.tracks[static_cast<std::size_t>(s.push->object)] : -1) << " from ("
         << fixed(s.push->start.x(), 3) << ", " << fixed(s.push->start.y(), 3) << ") along ("
         << fixed(s.push->direction.x(), 2) << ", " << fixed(s.push->direction.y(), 2) << ")";
    } else {
      md << "stop: " << to_string(s.stop);
    }
    md << " | "
       << (s.outcome ? std::string(to_string(s.outcome->status)) +
                           (s.outcome->message.empty() ? "" : ": " + s.outcome->message)
                     : "")
       << " |\n";
  }
  md << "\n| object | name | visible before | visible after | CD before (mm) | CD after (mm) "
        "|\n|---|---|---|---|---|---|\n";
  for (const json& jo : ev.objects) {
    if (!jo["evaluated"].get<bool>()) continue;
    md << "| " << jo["object"].get<int>() << " | " << jo["name"].get<std::string>() << " | "
       << fixed(jo["visible_fraction_before"].get<double>(), 2) << " | "
       << fixed(jo["visible_fraction_after"].get<double>(), 2) << " | "
       << fixed(jo["cd_before"].get<double>() * 1000, 2) << (jo["state_before"] == "missing" ? " (hidden)" : "")
       << " | " << fixed(jo["cd_after"].get<double>() * 1000, 2) << (jo["state_after"] == "missing" ? " (hidden)" : "")
       << (jo["off_table"].get<bool>() ? " (off the table)" : "") << " |\n";
  }
  return md.str();
}

ViewerEpisode viewer_episode(const LoopRun& run, const Evaluation& ev) {
  const Options& o = run.options;
  const auto& world = run.world;
  const auto& rec = run.recording;
  const ExplorationResult& result = run.result;
  const int n = ev.n;
  ViewerEpisode view;
  view.title =
      "ur5_push_loop: " + o.scene + " scene, seed " + std::to_string(o.seed) + ", " + o.estimator + ", " + o.strategy;
  view.steps = result.steps;
  const std::size_t ns = result.steps.size();
  CLUTTEREST_CHECK(rec.poses.size() >= ns, "ur5_push_loop: fewer observations than steps");
  for (int k = 0; k < n; ++k) {
    const std::size_t ks = static_cast<std::size_t>(k);
    ViewerObject obj{k, world.model(k).name, world.model(k).mesh};
    if (!rec.off[0][ks]) obj.cd_before = ev.score0.objects[ks].cd, obj.cd_after = ev.score1.objects[ks].cd;
    view.objects.push_back(std::move(obj));
  }
  for (std::size_t s = 0; s < ns; ++s) {
    std::vector<int> of;
    for (const ObjectEstimate& e : result.steps[s].estimates) {
      const int k = object_of(run, s, e.instance);
      of.push_back(k >= 0 && k < n ? k : -1);
    }
    view.object_of.push_back(std::move(of));
    view.poses.push_back(rec.poses[s]);
    view.off.push_back(rec.off[s]);
    view.visible.push_back(rec.visible[s]);
  }
  if (run.paths && run.paths->size() == ns) view.paths = *run.paths;
  return view;
}

}  // namespace

void write_report(const LoopRun& run) {
  const Options& o = run.options;
  const std::vector<TriangleMesh> meshes = true_meshes(run);
  const SceneScorer scorer(meshes, scoring_settings(o));
  const Evaluation ev = evaluate(run, scorer, meshes);
  write_clouds(run, scorer, ev);
  write_text_atomic(o.out + "/summary.json", summary_json(run, ev).dump(2) + "\n");
  write_text_atomic(o.out + "/report.md", report_md(run, ev));
  const ViewerFiles viewer = write_viewer(o.out, viewer_episode(run, ev));
  if (!viewer.warning.empty()) std::fprintf(stderr, "%s\n", viewer.warning.c_str());
  std::printf(
      "%d pushes (%d executed), stop: %s; mean CD %.2f mm -> %.2f mm, better rate %.1f %%; %.1f s wall, %.1f s CPU; "
      "wrote %s\n",
      run.result.pushes, run.result.executed, to_string(run.result.stop), ev.mean0 * 1000, ev.mean1 * 1000,
      ev.better_rate * 100, run.wall_seconds, run.cpu_seconds, o.out.c_str());
  std::printf("viewer: %s (%.1f MB)\n", viewer.html.c_str(), static_cast<double>(viewer.bytes) / 1e6);
}

}  // namespace ur5_push_loop
