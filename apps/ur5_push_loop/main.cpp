// ur5_push_loop: the main demo. A cluttered Bullet scene (BulletWorld), the top-down RGB-D
// camera, scale and shape estimation with the shipped model, Eq. (7) fusion, the uncertainty map,
// the uncertainty-guided strategy (Eq. 8-9) with the FCL feasibility check, and a simulated UR5
// that pushes, until every object is certain (< threshold), 10 pushes in all or 2 per object.
// Writes to --out:
//   step_NN_rgb.png, step_NN_uncertainty.png (with the chosen push), step_NN_height.png
//   final_estimate_<k>.ply  completed cloud of true object k at the end (property "uncertainty")
//   truth_<k>.ply           points sampled on true object k's mesh where it finally lies
//   summary.json            scene, every step (push, outcome, uncertainties), CD before/after
//   report.md               the same, readable
//   viewer.html             every step in 3D, offline (viewer_files/: three.js; docs/viewer.md)
//
//   ur5_push_loop [--scene easy|normal|hard|challenging|sparse|corner] [--seed 1] [--out out/demo]
//                 [--estimator learned|paper|prism|passthrough] [--model FILE] [--strategy guided|...]
//                 [--objects DIR] [--threshold 0.15] [--max-pushes 10] [--per-object 2]
//                 [--fusion radial-exp|radial-exp-0.6|radial-exp-0.4|linear|max|either] [--sensor exact|realistic] [--segmentation given|auto]

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "clutterest/core/timing.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest/sensing/remembering_segmenter.hpp"
#include "clutterest_app/cli.hpp"
#include "clutterest_app/default_model.hpp"
#include "clutterest_app/depth_segmenter.hpp"
#include "clutterest_app/draw.hpp"
#include "clutterest_app/estimators.hpp"
#include "clutterest_app/obj_loader.hpp"
#include "clutterest_app/policies.hpp"
#include "clutterest_app/policy_flags.hpp"
#include "clutterest_app/png.hpp"
#include "clutterest_app/processed_world.hpp"
#include "clutterest_app/segmenting_world.hpp"
#include "clutterest_app/viewer.hpp"
#include "clutterest_bullet/ur5_reach.hpp"
#include "report.hpp"

using namespace clutterest;
using namespace clutterest_app;
using clutterest::bullet::BulletWorld;
using clutterest::bullet::ClutterSettings;
using ur5_push_loop::Options;

namespace {

int run(int argc, char** argv) {
  Options o;
  CLI::App app("ur5_push_loop: interactive shape estimation in a simulated clutter with a UR5 pusher");
  app.add_option("--scene", o.scene,
                 "bin drops: easy (10), normal (15), hard (20), challenging (20, narrower bin), "
                 "corner (hard with two walls kept); sparse (20 spread over 0.5 m)")
      ->check(CLI::IsMember(clutterest::bullet::ClutterSettings::difficulties()))
      ->capture_default_str();
  app.add_option("--num-objects", o.objects, "override the scene's object count")->capture_default_str();
  app.add_option("--seed", o.seed, "scene and estimation seed")->capture_default_str();
  app.add_option("--out", o.out, "output directory (created)")->capture_default_str();
  add_policy_flags(
      app,
      {.estimator = o.estimator, .model = o.model, .strategy = o.strategy, .checker = o.checker, .fusion = o.fusion});
  bool no_support = false;
  app.add_flag("--no-support", no_support, "completions keep their bottoms at the table (sensing/support.hpp)");
  app.add_option("--objects", o.mesh_dir, "directory of .obj meshes to use instead of the catalogue")
      ->check(CLI::ExistingDirectory);
  app.add_option("--threshold", o.threshold, "stop when every object's uncertainty is below this")
      ->capture_default_str();
  app.add_option("--max-pushes", o.max_pushes, "pushes in all")->capture_default_str();
  app.add_option("--per-object", o.per_object, "pushes per object")->capture_default_str();
  app.add_option("--threads", o.threads, "estimation threads (0 = all cores)")->capture_default_str();
  app.add_option("--segmentation", o.segmentation,
                 "instance masks: given (the renderer's), auto (PCL, from depth alone) or remembering (PCL, "
                 "repaired with the previous frame: sensing/remembering_segmenter.hpp); docs/segmentation.md")
      ->check(CLI::IsMember({"given", "auto", "remembering"}))
      ->capture_default_str();
  add_depth_flags(app, o.depth_filter, o.depth_completion);
  app.add_option("--sensor", o.sensor,
                 "depth sensor: exact or realistic (a RealSense D435-like camera, docs/sensor.md; without "
                 "--estimator, realistic runs union-calibrated-realistic)")
      ->check(CLI::IsMember({"exact", "realistic"}))
      ->capture_default_str();
  app.add_option("--depth-noise", o.depth_noise, "sigma of Gaussian depth noise, metres")->capture_default_str();
  bool no_freeze = false;
  add_physics_flag(app, no_freeze);
  if (!clutterest_app::parse_args(app, argc, argv)) return 0;
  CLUTTEREST_CHECK(o.objects >= 0, "--num-objects must be >= 0");
  if (app.count("--estimator") == 0) o.estimator = default_estimator_for(o.sensor);

  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = clutterest::process_cpu_seconds();
  const std::vector<ObjectModel> models = o.mesh_dir.empty() ? ycb_catalogue() : load_object_directory(o.mesh_dir);

  Explorer ex;
  ex.settings.seed = o.seed;
  ex.settings.threads = o.threads;
  ex.settings.budget.threshold = o.threshold;
  ex.settings.budget.total = o.max_pushes;
  ex.settings.budget.per_object = o.per_object;
  o.support = !no_support;
  ex.settings.support.enabled = o.support;
  ex.settings.budget.validate();  // before the scene is built: bad settings fail at once
  if (estimator_needs_model(o.estimator)) {
    const DataLookup m = locate_model(o.model, argv[0]);
    CLUTTEREST_CHECK(m.found(), m.error() + " (train one with train_model, or use --estimator prism)");
    o.model = std::filesystem::absolute(m.path).lexically_normal().string();
    o.model_origin = m.origin;
    std::printf("model: %s (%s)\n", o.model.c_str(), o.model_origin.c_str());
  }
  std::vector<TriangleMesh> catalogue;  // what "known" fits: the scene's own objects
  for (const ObjectModel& m : models) catalogue.push_back(m.mesh);
  const Estimators estimators = Estimators::make(o.estimator, o.model, 0.0f, std::move(catalogue));
  ex.shape.est = ex.scale.est = estimators;
  ex.shape.cache = ex.scale.cache = std::make_shared<EstimateCache>();  // unchanged clouds keep their estimate
  ex.strategy = make_strategy(o.strategy);
  ex.checker = make_checker(o.checker);
  ex.fusion = make_fusion(o.fusion);

  // The simulated pusher: a 1.5 cm square fingertip, travelling 0.2 m above the table.
  BulletWorld::Settings ws;
  ws.depth_noise = o.depth_noise;
  o.freeze_at_rest = !no_freeze;
  ws.physics.freeze_at_rest = o.freeze_at_rest;
  ws.sensor = bullet::sensor_by_name(o.sensor);
  adapt_to_sensor(ex.checker, ws.sensor, ws.camera.camera_to_world.translation().z());  // the table's depth
  ws.noise_seed = derive_seed(o.seed, 77);
  if (ex.checker.first.holds<FclCheck>()) {
    FclCheck::Settings& fcl = ex.checker.first.get<FclCheck>().settings;
    fcl.tip = FclCheck::Settings::Tip::box;
    fcl.tip_radius = static_cast<float>(0.5 * ws.arm.tool_width);
    fcl.approach_height = static_cast<float>(ws.arm.approach_height);
  }

  BulletWorld world(ws);
  ex.checker.reach.set(world.reach_check());  // the arm's IK over every waypoint, before a push is chosen
  ClutterSettings clutter = ClutterSettings::for_difficulty(o.scene);
  if (o.objects > 0) clutter.num_objects = o.objects;
  const bullet::SceneReport scene = world.generate(models, clutter, o.seed);
  std::printf(
      "scene %s, seed %llu: %d objects dropped over %.2f m, %s in %.1f s simulated (%.2f s CPU), %d off the table\n",
      o.scene.c_str(), static_cast<unsigned long long>(o.seed), clutter.num_objects, clutter.region,
      scene.settled ? "settled" : "NOT settled", scene.steps * ws.physics.time_step, scene.cpu_seconds,
      scene.objects_off_table);

  std::filesystem::create_directories(o.out);
  const std::string dir = o.out + "/";
  RecordingWorld<BulletWorld> rec(world);
  rec.keep_colors = true;
  auto step_name = [&](int i, const char* what) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "step_%02d_%s.png", i, what);
    return dir + buf;
  };
  const double loop_cpu0 = clutterest::process_cpu_seconds();
  std::vector<std::vector<Vec3>> paths;  // per step: the simulated fingertip's path (viewer.html)
  auto on_step = [&](const ExplorationStep& s) {
    paths.push_back(s.push && s.outcome ? sweep_path(world.last_push().tip_trajectory, s.push->start.z())
                                        : std::vector<Vec3>{});
    write_png_rgb(step_name(s.index, "rgb"), rec.colors.back());
    write_png_rgb(step_name(s.index, "height"), render_height_map(s.heights));
    write_png_rgb(step_name(s.index, "uncertainty"),
                  render_uncertainty_map(s.uncertainty, s.push ? &*s.push : nullptr));
    float umax = 0.0f;
    for (float u : s.object_uncertainty) umax = std::max(umax, u);
    std::printf("step %d: %zu objects, max uncertainty %.3f", s.index, s.estimates.size(), umax);
    if (s.push && s.outcome) {
      const int track = s.push->object >= 0 ? s.tracks[static_cast<std::size_t>(s.push->object)] : -1;
      std::printf(", push track %d from (%.3f, %.3f) along (%.2f, %.2f): %s%s%s", track, s.push->start.x(),
                  s.push->start.y(), s.push->direction.x(), s.push->direction.y(), to_string(s.outcome->status),
                  s.outcome->message.empty() ? "" : " - ", s.outcome->message.c_str());
    } else {
      std::printf(", stop: %s", to_string(s.stop));
    }
    std::printf("\n");
    std::fflush(stdout);
  };
  // A noisy sensor's frames are completed and smoothed inside their masks; with --segmentation
  // auto or remembering the explorer sees the segmenter's masks, computed from depth alone.
  const bool noisy = !(ws.sensor.is_exact() && ws.depth_noise == 0);
  std::vector<std::vector<int>> object_of_segment;
  std::vector<SegmentationScore> segmentation;
  const auto segmented = [&](auto segmenter) {
    SegmentingWorld<RecordingWorld<BulletWorld>, decltype(segmenter)> seen{rec, std::move(segmenter)};
    seen.processing = DepthProcessing::for_sensor(noisy, o.depth_filter, o.depth_completion, true);
    AnyWorld any(seen);
    ExplorationResult r = ex.run(any, on_step);
    object_of_segment = std::move(seen.object_of_segment);
    segmentation = std::move(seen.scores);
    return r;
  };
  ProcessedWorld<RecordingWorld<BulletWorld>> processed{
      rec, DepthProcessing::for_sensor(noisy, o.depth_filter, o.depth_completion)};
  const bool given = o.segmentation == "given";
  // Every world behind one type: the explorer's loop is compiled once.
  const auto run_on = [&](auto& w) {
    AnyWorld any(w);
    return ex.run(any, on_step);
  };
  const ExplorationResult result = o.segmentation == "auto"          ? segmented(PclSegmenter{})
                                   : o.segmentation == "remembering" ? segmented(RememberingSegmenter<PclSegmenter>{})
                                   : processed.processing.empty()    ? run_on(rec)
                                                                     : run_on(processed);
  const double loop_cpu = clutterest::process_cpu_seconds() - loop_cpu0;

  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  ur5_push_loop::write_report({o, clutter, scene, world, rec, result, wall, clutterest::process_cpu_seconds() - cpu0,
                               loop_cpu, given ? nullptr : &object_of_segment, &paths,
                               given ? nullptr : &segmentation});
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return run_main(argc, argv, run); }
