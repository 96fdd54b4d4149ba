// plan_push: one perception-action decision from files, the piece a robot integration (a ROS
// node, say) wraps. Reads a depth image (16-bit PNG, millimetres), an instance-mask PNG (8 or
// 16 bit, 0 = background) and the camera (JSON: intrinsics and camera_to_world); runs scale and
// shape estimation, fusion (Eq. 7), the maps, the strategy and the feasibility check; writes
//   <out>/uncertainty.png   the uncertainty map with the chosen push (red arrow)
//   <out>/height.png        the observed height map
//   <out>/instance.png      the observed instance map
//   <out>/completed_<id>.ply the completed cloud of each object (property "uncertainty" = fused)
//   <out>/plan.json         the chosen push (or null and the stop reason), per-object summary,
//                           the candidates and their checks, and with --truth the score of
//                           every true object (eval/scoring.hpp, docs/reproduction.md)
// Bad or inconsistent inputs end with one line on stderr and exit code 1.
//
//   plan_push --depth d.png --mask m.png --camera cam.json --out out/ [--estimator learned|paper|prism|passthrough]
//             [--masks auto]   segment the depth image with PCL instead (docs/segmentation.md)
//             [--truth truth.json]   {"objects": [{"instance": 3, "mesh": "mug.obj", "pose": ...}]}
//   (mesh paths relative to the truth file; "pose" optional, identity when the mesh is posed already)

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "clutterest/eval/segmentation.hpp"
#include "clutterest/pcl/io.hpp"
#include "clutterest/sensing/depth_processing.hpp"
#include "clutterest_app/atomic_file.hpp"
#include "clutterest_app/cli.hpp"
#include "clutterest_app/default_model.hpp"
#include "clutterest_app/depth_segmenter.hpp"
#include "clutterest_app/draw.hpp"
#include "clutterest_app/estimators.hpp"
#include "clutterest_app/policies.hpp"
#include "clutterest_app/policy_flags.hpp"
#include "clutterest_app/png.hpp"
#include "clutterest_app/viewer.hpp"
#include "inputs.hpp"
// With the Bullet adapter on the include path (apps/plan_push/CMakeLists.txt): the UR5's reach.
#if __has_include("clutterest_bullet/ur5_reach.hpp")
#define CLUTTEREST_PLAN_PUSH_BULLET 1
#include "clutterest_bullet/bullet_world.hpp"
#include "clutterest_bullet/ur5_reach.hpp"
#endif

using namespace clutterest;
using namespace clutterest_app;
using namespace plan_push;

namespace {

int run(int argc, char** argv) {
  Options o;
  CLI::App app("plan_push: estimate shapes, map uncertainty and choose a collision-checked push");
  app.add_option("--depth", o.depth, "depth image, 16-bit PNG (millimetres, 0 = no return)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--mask", o.mask,
                 "instance mask PNG, 8 or 16 bit (0 = background); with --masks auto, "
                 "optional: relates the segments to --truth's instance ids")
      ->check(CLI::ExistingFile);
  app.add_option("--masks", o.masks,
                 "given (--mask) or auto (segmented from the depth image alone by PCL, "
                 "docs/segmentation.md)")
      ->check(CLI::IsMember({"given", "auto"}))
      ->capture_default_str();
  app.add_option("--depth-filter", o.depth_filter,
                 "px radius of the depth smoothing inside each instance mask before "
                 "estimation (sensing/depth_filter.hpp; 4 suits an active-stereo camera such as the D435), 0 = off")
      ->check(CLI::Range(0, 32))
      ->capture_default_str();
  app.add_flag("--depth-completion", o.depth_completion,
               "fill the pixels the camera lost inside each mask from the surface seen around them, before the "
               "filter (sensing/depth_completion.hpp)");
  app.add_option("--camera", o.camera, "camera JSON (intrinsics + camera_to_world)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", o.out, "output directory (created)")->capture_default_str();
  add_policy_flags(
      app,
      {.estimator = o.estimator, .model = o.model, .strategy = o.strategy, .checker = o.checker, .fusion = o.fusion});
  app.add_option("--arm", o.arm,
                 "ur5: refuse pushes out of the reach of the simulated UR5's mount "
                 "(docs/bullet.md; needs the Bullet adapter), none: no reach check")
      ->check(CLI::IsMember({"ur5", "none"}))
      ->capture_default_str();
  app.add_option("--depth-scale", o.depth_scale, "metres per depth unit")->capture_default_str();
  app.add_option("--seed", o.seed, "random seed")->capture_default_str();
  app.add_option("--threads", o.threads, "estimation threads (0 = all cores)")->capture_default_str();
  app.add_option("--pushes-done", o.pushes_done, "pushes already made (total budget)")->capture_default_str();
  app.add_option("--threshold", o.threshold, "stop when every object is below this")->capture_default_str();
  app.add_option("--distance", o.distance, "push distance, metres")->capture_default_str();
  app.add_option("--push-height", o.push_height, "push height above the table, metres")->capture_default_str();
  app.add_option("--truth", o.truth, "true objects (JSON: instance, .obj mesh, pose) to score the estimates against")
      ->check(CLI::ExistingFile);
  app.add_option("--truth-points", o.truth_points, "samples per true surface when scoring")->capture_default_str();
  if (!clutterest_app::parse_args(app, argc, argv)) return 0;
  CLUTTEREST_CHECK(o.depth_scale > 0.0 && std::isfinite(o.depth_scale), "--depth-scale must be positive");
  CLUTTEREST_CHECK(o.distance > 0.0f && o.push_height > 0.0f, "--distance and --push-height must be positive");

  CLUTTEREST_CHECK(o.masks == "auto" || !o.mask.empty(), "--mask is required (or --masks auto)");
  Observation obs = read_observation(o);
  std::vector<int> given_of;  // --masks auto: segment id -> --mask id (0 = none)
  if (o.masks == "auto") {
    const InstanceMask given = obs.mask;
    obs.mask = clutterest_app::PclSegmenter{}(obs);
    given_of = matched_truth_ids(obs.mask, given);
  }
  DepthCompletionStats completed;  // completion, then smoothing, inside the masks
  DepthProcessing::for_sensor(false, o.depth_filter, o.depth_completion, o.masks == "auto").apply(obs, &completed);
  CLUTTEREST_CHECK(o.truth_points >= 16, "--truth-points must be at least 16");
  const Truth truth = o.truth.empty() ? Truth{} : read_truth(o.truth);  // before any work: fail early

  Explorer ex;
  ex.settings.seed = o.seed;
  ex.settings.threads = o.threads;
  ex.settings.budget.threshold = o.threshold;
  const bool learned = estimator_needs_model(o.estimator);
  if (learned) {
    const DataLookup m = locate_model(o.model, argv[0]);
    CLUTTEREST_CHECK(m.found(), m.error() + " (train one with train_model, or use --estimator prism)");
    o.model = std::filesystem::absolute(m.path).lexically_normal().string();
  }
  const Estimators estimators = Estimators::make(o.estimator, o.model);
  ex.shape.est = ex.scale.est = estimators;
  ex.strategy = make_strategy(o.strategy);
  set_push_geometry(ex.strategy, o.distance, o.push_height);
  ex.checker = make_checker(o.checker);
  if (o.arm == "ur5") {
#ifdef CLUTTEREST_PLAN_PUSH_BULLET
    ex.checker.reach.set(bullet::BulletWorld().reach_check());  // an empty world: its arm at home
#else
    throw Error("--arm ur5 needs plan_push built with the Bullet adapter; pass --arm none");
#endif
  }
  ex.fusion = make_fusion(o.fusion);

  ExplorationStep rec = ex.perceive(obs, 0);
  ex.choose(rec, o.pushes_done);

  std::filesystem::create_directories(o.out);
  const std::string dir = o.out + "/";
  write_png_rgb(dir + "height.png", render_height_map(rec.heights));
  write_png_rgb(dir + "instance.png", render_instance_map(rec.heights.instance));
  write_png_rgb(dir + "uncertainty.png", render_uncertainty_map(rec.uncertainty, rec.push ? &*rec.push : nullptr));
  for (const ObjectEstimate& e : rec.estimates) {
    if (e.shape.points.cols() == 0) continue;
    write_atomic(dir + "completed_" + std::to_string(e.instance) + ".ply",
                 [&](const std::string& tmp) { write_ply_with_scalars(tmp, e.shape.points, e.fused, "uncertainty"); });
  }
  json checks = json::array();
  for (const FeasibilityResult& r : rec.checks) {
    checks.push_back({{"feasible", r.feasible},
                      {"shifted", r.shifted},
                      {"clipped", r.clipped},
                      {"reason", r.reason},
                      {"push", to_json(r.push)}});
  }
  json candidates = json::array();
  for (const Push& p : rec.candidates) candidates.push_back(to_json(p));
  json plan = {{"push", rec.push ? to_json(*rec.push) : json(nullptr)},
               {"stop", to_string(rec.stop)},
               {"strategy", o.strategy},
               {"checker", o.checker},
               {"arm", o.arm},
               {"fusion", o.fusion},
               {"masks", o.masks},
               {"depth_filter", o.depth_filter},
               {"depth_completion",
                o.depth_completion ? json{{"lost", completed.lost}, {"filled", completed.filled}} : json(nullptr)},
               {"estimator", o.estimator},
               {"model", learned ? o.model : ""},
               {"threshold", o.threshold},
               {"objects", object_summary(rec)},
               {"candidates", candidates},
               {"checks", checks},
               {"map",
                {{"width", rec.heights.grid.width},
                 {"height", rec.heights.grid.height},
                 {"resolution", rec.heights.grid.resolution},
                 {"x_min", rec.heights.grid.x_min},
                 {"y_max", rec.heights.grid.y_max},
                 {"convention", "u along +x, v along -y"}}}};
  if (!o.truth.empty()) plan["score"] = score_against(truth, rec, o, given_of);
  if (rec.push) plan["push"]["target_instance"] = rec.estimates[static_cast<std::size_t>(rec.push->object)].instance;
  write_text_atomic(dir + "plan.json", plan.dump(2) + "\n");
  {  // viewer.html: the one step in 3D, with the truth when --truth gave it (docs/viewer.md)
    ViewerEpisode view;
    view.title = "plan_push: " + o.depth;
    view.steps = std::span<const ExplorationStep>(&rec, 1);
    std::vector<int> objects;
    for (const ObjectEstimate& e : rec.estimates) {
      const auto it = std::find(truth.instances.begin(), truth.instances.end(), given_id(given_of, e.instance));
      objects.push_back(it == truth.instances.end() ? -1 : static_cast<int>(it - truth.instances.begin()));
    }
    view.object_of = {objects};
    for (std::size_t k = 0; k < truth.meshes.size(); ++k) {
      ViewerObject obj{truth.instances[k], "instance " + std::to_string(truth.instances[k]), truth.meshes[k]};
      obj.cd_before = plan["score"]["objects"][k]["cd"].get<double>();
      view.objects.push_back(obj);
    }
    if (!truth.meshes.empty()) view.poses = {truth.poses};
    const ViewerFiles files = write_viewer(o.out, view);
    if (!files.warning.empty()) std::fprintf(stderr, "%s\n", files.warning.c_str());
    std::printf("viewer: %s (%.1f MB)\n", files.html.c_str(), static_cast<double>(files.bytes) / 1e6);
  }
  if (rec.push) {
    std::printf("push object %d (instance %d) from (%.3f, %.3f, %.3f) along (%.3f, %.3f) for %.3f m\n",
                rec.push->object, rec.estimates[static_cast<std::size_t>(rec.push->object)].instance,
                rec.push->start.x(), rec.push->start.y(), rec.push->start.z(), rec.push->direction.x(),
                rec.push->direction.y(), rec.push->distance);
  } else {
    std::printf("no push: %s\n", to_string(rec.stop));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return run_main(argc, argv, run); }
