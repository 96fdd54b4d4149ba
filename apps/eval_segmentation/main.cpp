// eval_segmentation: segments Bullet bin scenes from their depth alone with the PCL segmenter
// (pcl/segmentation.hpp) and scores it against the renderer's masks (eval/segmentation.hpp):
// matched IoU, precision / recall / AP at IoU 0.5, over- and under-segmented objects, for all
// objects and for those >= 50 % visible (eval/occlusion.hpp). Definitions: docs/segmentation.md.
//
//   eval_segmentation [--scenes N] [--seed S] [--difficulty hard] [--sensor exact|gaussian|realistic]
//                     [--depth-noise M] [--json FILE] [--smoothness R] [--curvature C]
//                     [--concavity R] [--min-height M] [--median PX] [--bilateral PX]
//                     [--completion] [--claim-band PX]
//
// --completion (realistic sensor): the depth completion inside masks scored against the
// renderer's exact depth of the same scene (completion.hpp).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "clutterest/eval/occlusion.hpp"
#include "clutterest/eval/segmentation.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest/pcl/segmentation.hpp"
#include "clutterest_app/atomic_file.hpp"
#include "clutterest_app/cli.hpp"
#include "clutterest_app/json.hpp"
#include "clutterest_bullet/bullet_world.hpp"
#include "completion.hpp"

using namespace clutterest;
using clutterest_app::json;

namespace {

json to_json(const SegmentationScore& s) {
  return {
      {"objects", s.objects},           {"predictions", s.predictions},       {"true_positives", s.true_positives},
      {"precision50", s.precision50()}, {"recall50", s.recall50()},           {"ap50", s.ap50()},
      {"mean_iou", s.mean_iou()},       {"over_segmented", s.over_segmented}, {"under_segmented", s.under_segmented}};
}

json to_json(const DepthSegmentationSettings& s) {
  return {{"plane_stride", s.plane_stride},
          {"plane_distance", s.plane_distance},
          {"plane_max_tilt", s.plane_max_tilt},
          {"plane_iterations", s.plane_iterations},
          {"min_height", s.min_height},
          {"median_window", s.median_window},
          {"median_max_move", s.median_max_move},
          {"bilateral_sigma_s", s.bilateral_sigma_s},
          {"bilateral_sigma_r", s.bilateral_sigma_r},
          {"normal_smoothing", s.normal_smoothing},
          {"max_depth_change", s.max_depth_change},
          {"neighbours", s.neighbours},
          {"smoothness_angle", s.smoothness_angle},
          {"curvature", s.curvature},
          {"min_region_points", s.min_region_points},
          {"fill_distance", s.fill_distance},
          {"min_patch_pixels", s.min_patch_pixels},
          {"min_contact", s.min_contact},
          {"concavity_tolerance", s.concavity_tolerance},
          {"min_segment_pixels", s.min_segment_pixels}};
}

void print_row(const char* name, const SegmentationScore& s) {
  std::printf(
      "  %-12s objects %4d  predictions %4d  AP50 %.3f  precision50 %.3f  recall50 %.3f  mean IoU %.3f  "
      "over %3d  under %3d\n",
      name, s.objects, s.predictions, s.ap50(), s.precision50(), s.recall50(), s.mean_iou(), s.over_segmented,
      s.under_segmented);
}

int run(int argc, char** argv) {
  CLI::App app{"Segment Bullet bin scenes from depth with PCL and score against the renderer's masks"};
  int scenes = 10;
  std::uint64_t seed = 1;
  std::string difficulty = "hard", sensor = "exact", json_path;
  float depth_noise = 0.002f;
  DepthSegmentationSettings settings;
  app.add_option("--scenes", scenes, "number of scenes (seeds S .. S + N - 1)")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "first scene seed")->capture_default_str();
  app.add_option("--difficulty", difficulty,
                 "easy, normal, hard, challenging, corner (bin drops; corner keeps two walls) or sparse (spread)")
      ->check(CLI::IsMember(clutterest::bullet::ClutterSettings::difficulties()))
      ->capture_default_str();
  app.add_option("--sensor", sensor,
                 "exact (the renderer's depth), gaussian (BulletWorld's additive depth noise) or "
                 "realistic (a RealSense D435-like camera, docs/sensor.md)")
      ->check(CLI::IsMember({"exact", "gaussian", "realistic"}))
      ->capture_default_str();
  app.add_option("--depth-noise", depth_noise, "m: sigma of the gaussian sensor")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--json", json_path, "write the metrics as JSON");
  bool completion = false;
  int claim_band = 2;
  app.add_flag("--completion", completion,
               "with --sensor realistic: score the depth completion inside masks (sensing/depth_completion.hpp) "
               "against the exact depth");
  app.add_option("--claim-band", claim_band, "px: --completion's band with the segmenter's masks, 0 = none")
      ->check(CLI::Range(0, 3))
      ->capture_default_str();
  app.add_option("--smoothness", settings.smoothness_angle, "rad: region growing's smoothness angle")
      ->capture_default_str();
  app.add_option("--curvature", settings.curvature, "region growing's curvature threshold")->capture_default_str();
  app.add_option("--concavity", settings.concavity_tolerance, "rad: LCCP's concavity tolerance")->capture_default_str();
  app.add_option("--min-height", settings.min_height, "m: height above the table plane of an object point")
      ->capture_default_str();
  app.add_option("--median", settings.median_window, "px: median filter window on the depth, 0 = off")
      ->capture_default_str();
  app.add_option("--bilateral", settings.bilateral_sigma_s, "px: bilateral filter sigma on the depth, 0 = off")
      ->capture_default_str();
  if (!clutterest_app::parse_args(app, argc, argv)) return 0;

  const PclDepthSegmenter segmenter(settings);  // validates the settings
  const std::vector<ObjectModel> models = ycb_catalogue();
  const bullet::ClutterSettings clutter = bullet::ClutterSettings::for_difficulty(difficulty);
  bullet::WorldSettings world_settings;
  world_settings.with_arm = false;
  if (sensor == "realistic") world_settings.sensor = bullet::sensor_by_name(sensor);
  world_settings.noise_seed = seed;
  if (sensor == "gaussian") {
    world_settings.depth_noise = depth_noise;
    world_settings.noise_seed = seed;
  }
  bullet::BulletWorld world(world_settings);
  CLUTTEREST_CHECK(!completion || sensor == "realistic", "--completion needs --sensor realistic");
  std::optional<bullet::BulletWorld> exact_world;  // the same scenes with the renderer's depth
  if (completion) {
    bullet::WorldSettings e = world_settings;
    e.sensor = SensorModel::exact();
    exact_world.emplace(e);
  }
  eval_segmentation::CompletionScore completed;
  SegmentationScore all, visible;
  json per_scene = json::array();
  double ms_total = 0.0;
  for (int k = 0; k < scenes; ++k) {
    const std::uint64_t s = seed + static_cast<std::uint64_t>(k);
    world.generate(models, clutter, s);
    const Observation obs = world.observe();
    std::vector<TriangleMesh> meshes = world.world_meshes();
    for (int i = 0; i < world.num_objects(); ++i) {
      if (world.off_table(i)) meshes[static_cast<std::size_t>(i)] = TriangleMesh{};
    }
    const std::vector<double> fraction = visible_fractions(obs.camera, meshes, obs.mask);
    std::vector<bool> counted(fraction.size());
    for (std::size_t i = 0; i < fraction.size(); ++i) counted[i] = fraction[i] >= 0.5;  // NaN: not counted

    const auto t0 = std::chrono::steady_clock::now();
    const DepthSegmentation seg = segmenter.segment(obs);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ms_total += ms;
    const SegmentationScore a = score_segmentation(seg.mask, obs.mask);
    const SegmentationScore v = score_segmentation(seg.mask, obs.mask, counted);
    all += a;
    visible += v;
    if (exact_world) {
      exact_world->generate(models, clutter, s);
      const Observation truth = exact_world->observe();
      CLUTTEREST_CHECK(truth.mask.data == obs.mask.data, "eval_segmentation: the exact scene differs");
      eval_segmentation::score_completion(obs.depth, truth.depth, obs.mask, seg.mask, claim_band, completed);
    }
    per_scene.push_back({{"seed", s},
                         {"segments", seg.objects},
                         {"table_found", seg.table_found},
                         {"ms", ms},
                         {"all", to_json(a)},
                         {"visible50", to_json(v)}});
    std::printf("scene %llu: %d segments for %d objects (%d >= 50 %% visible), AP50 %.3f / %.3f, %.0f ms\n",
                static_cast<unsigned long long>(s), seg.objects, a.objects, v.objects, a.ap50(), v.ap50(), ms);
  }
  std::printf("%s, %d scenes from seed %llu, sensor %s:\n", difficulty.c_str(), scenes,
              static_cast<unsigned long long>(seed), sensor.c_str());
  print_row("all", all);
  print_row(">= 50 % vis", visible);
  std::printf("  segmentation %.1f ms per frame (mean)\n", ms_total / scenes);
  if (completion) eval_segmentation::print(completed);
  if (!json_path.empty()) {
    const json j = {{"difficulty", difficulty},
                    {"sensor", sensor},
                    {"depth_noise", sensor == "gaussian" ? json(depth_noise) : json(nullptr)},
                    {"seed", seed},
                    {"scenes", scenes},
                    {"ms_mean", ms_total / scenes},
                    {"settings", to_json(settings)},
                    {"all", to_json(all)},
                    {"visible50", to_json(visible)},
                    {"per_scene", per_scene},
                    {"completion", completion ? eval_segmentation::to_json(completed) : json(nullptr)}};
    clutterest_app::write_text_atomic(json_path, j.dump(2) + "\n");
  }
  return 0;
}

}  // namespace

// Parse errors and anything that escapes: one line on stderr, non-zero exit (clutterest_app/cli.hpp).
int main(int argc, char** argv) { return clutterest_app::run_main(argc, argv, run); }
