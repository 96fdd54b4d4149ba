#pragma once
// ur5_push_loop's options and its evaluation (report.cpp): the scoring of docs/reproduction.md on
// the recorded run, and the files summary.json, report.md, final_estimate_<k>.ply, truth_<k>.ply and viewer.html.

#include <cstdint>
#include <string>
#include <vector>

#include "clutterest/eval/segmentation.hpp"
#include "clutterest/explore/exploration_step.hpp"
#include "clutterest_app/default_estimator.hpp"
#include "clutterest_app/recording_world.hpp"
#include "clutterest_bullet/bullet_world.hpp"

namespace ur5_push_loop {

struct Options {
  std::string scene = "hard";  // easy | normal | hard | challenging
  int objects = 0;             // 0 = the scene's count
  std::uint64_t seed = 1;
  std::string out = "out/demo";
  std::string estimator = clutterest_app::default_estimator;  // or union | learned | paper | prism | passthrough
  std::string model;                                          // "" = the lookup of clutterest_app/default_model.hpp
  std::string model_origin;            // where the lookup found it ("--model", "install prefix", ...)
  std::string strategy = "guided";     // guided | guided-fig4 | random | exposure
  std::string checker = "fcl";         // fcl | fcl-shapes | heightmap | workspace
  std::string fusion = "radial-exp";   // radial-exp (Eq. 7) | linear | max
  std::string sensor = "exact";        // exact | realistic (docs/sensor.md)
  std::string segmentation = "given";  // given (the renderer's masks) | auto (PCL, from depth)
  int depth_filter = -1;               // px radius of the smoothing inside each mask (-1: 4 if noisy)
  bool depth_completion = false;       // fill lost pixels inside each mask (sensing/depth_completion.hpp)
  std::string mesh_dir;                // external .obj objects instead of the catalogue
  float threshold = 0.15f;
  int max_pushes = 10;
  int per_object = 2;
  int threads = 0;
  float depth_noise = 0.0f;
  int truth_points = 16384;
  bool freeze_at_rest = true;  // objects at rest are frozen (PhysicsSettings::freeze_at_rest)
  bool support = true;         // completions rest on what each object lies on (sensing/support.hpp)
};

/// What the run produced, for the report.
struct LoopRun {
  const Options& options;
  const clutterest::bullet::ClutterSettings& clutter;
  const clutterest::bullet::SceneReport& scene;
  const clutterest::bullet::BulletWorld& world;
  const clutterest_app::RecordingWorld<clutterest::bullet::BulletWorld>& recording;
  const clutterest::ExplorationResult& result;
  double wall_seconds = 0.0, cpu_seconds = 0.0, loop_cpu_seconds = 0.0;
  /// With segmented masks (auto, remembering): per step, segment id -> true object id + 1 (0 = none)
  /// (SegmentingWorld); null: the estimates carry the renderer's ids.
  const std::vector<std::vector<int>>* object_of_segment = nullptr;
  /// Per step: the pusher's actual path (empty without a push); null: none recorded.
  const std::vector<std::vector<clutterest::Vec3>>* paths = nullptr;
  /// With segmented masks: per step, the segments against the renderer's masks; null otherwise.
  const std::vector<clutterest::SegmentationScore>* segmentation = nullptr;
};

/// Scores the run (eval/scoring.hpp), writes the files into options.out and prints one line.
void write_report(const LoopRun& run);

}  // namespace ur5_push_loop
