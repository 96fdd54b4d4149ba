#pragma once
// The experiment sweep (the paper's Sec. IV, Tables I-II): difficulties x scenes x methods, each episode
// evaluated against the ground truth (episode.hpp), one JSON file per finished episode.
//
//   work items   (difficulty, scene, method[, threshold]) in a fixed order; --shard i/n keeps the
//                items with index % n == i, so independent jobs (a Slurm array, GNU parallel)
//                split the sweep and `merge` joins their files afterwards.
//   resumable    each finished episode is written at once (temp file + rename) under
//                <out>/episodes/<difficulty>/scene_NNN/<method>.json with the sweep's run key;
//                a rerun skips every item whose file exists with the same key.
//   exactness    Baseline is step 0 of any episode of the scene (every method starts from the same
//                bit-identical scene with the same estimator seeds), so it costs no episode of its
//                own unless it is the only method; threshold-independent methods (and the guided
//                one, by the prefix rule) run once at the lowest threshold and are cut at every
//                higher one (stop_step); results do not depend on --threads or on the sharding
//                (every seed is derived from --seed, the difficulty and the scene index).

#include <cstdint>
#include <string>
#include <vector>

#include "clutterest/core/types.hpp"
#include "clutterest/sensing/depth_processing.hpp"
#include "clutterest_app/default_estimator.hpp"
#include "clutterest_app/json.hpp"
#include "clutterest_experiment/names.hpp"

namespace clutterest_experiment {

using clutterest_app::number_or_null;
using nlohmann::json;

struct SweepSettings {
  std::vector<std::string> difficulties = dense_difficulties();
  std::vector<std::string> methods = all_methods();
  std::vector<float> thresholds = {0.15f, 0.2f, 0.25f};  ///< stop-rule thresholds (Table I)
  int scenes = 20;  ///< per difficulty (the default sweep: 41.8 min on 2 cores, docs/reproduction/history.md)
  std::uint64_t seed = 1;
  int threads = 2;          ///< episodes in parallel
  std::string objects_dir;  ///< "" = the procedural YCB catalogue
  std::string out = "experiment_out";
  std::string estimator = clutterest_app::default_estimator;  ///< estimators.hpp names
  std::string model;                                          ///< model file of the learned estimators
  std::string checker = "heightmap";                          ///< heightmap | workspace
  int per_object = 2;                                         ///< the paper: 2 pushes per object
  int total = 10;                                             ///< the paper: 10 pushes in all
  int num_objects = 0;                                        ///< > 0: overrides the difficulty's object count (tests)
  int shard_index = 0, shard_count = 1;
  Eigen::Index truth_points = 16384;
  bool reuse_estimates = true;         ///< estimate_cache.hpp: unchanged partial clouds keep their estimate
  bool hidden_extent = true;           ///< the explorer's hidden extent under occluders (docs/uncertainty.md)
  bool freeze_at_rest = true;          ///< the simulator freezes objects at rest (PhysicsSettings::freeze_at_rest)
  bool support = true;                 ///< completions rest on their support (sensing/support.hpp)
  float dead_radius = 0.15f;           ///< the arm's unreachable disk under its base (make_checker), metres
  std::string fusion = "radial-exp";   ///< radial-exp (Eq. 7) | linear | max
  std::string sensor = "exact";        ///< exact | realistic (docs/sensor.md)
  std::string segmentation = "given";  ///< given (the renderer's masks) | auto (PclDepthSegmenter) | remembering
  int depth_filter = -1;               ///< px smoothing inside the masks; -1: 4 with a noisy sensor, 0 = off
  bool depth_completion = false;       ///< fill lost pixels inside the masks (sensing/depth_completion.hpp)
  float memory_voxel = 0.001f;         ///< accumulation voxel of the -memory methods, metres
  bool isolated = true;                ///< also score every object estimated alone (the separation bound)
  bool progress = true;
  /// Also write every episode's viewer page, <out>/viewer/<difficulty>_scene_NNN_<method>.html
  /// (one viewer_files/ beside them all; docs/viewer.md). Output only: not part of the run key.
  bool viewer = false;

  /// Throws clutterest::Error naming the first setting that is out of range.
  void validate() const;
  /// The thresholds sorted, duplicates dropped.
  std::vector<float> sorted_thresholds() const;
};

/// The frames' processing of a sweep (--depth-filter, --depth-completion; noisy = not exact;
/// segmented masks claim a band around each segment, DepthProcessing::for_sensor).
inline clutterest::DepthProcessing depth_processing(const SweepSettings& s) {
  return clutterest::DepthProcessing::for_sensor(s.sensor != "exact", s.depth_filter, s.depth_completion,
                                                 s.segmentation != "given");
}

/// FNV-1a 64 of a string, hex.
std::string fnv1a_hex(const std::string& s);
/// fnv1a_hex of a file's bytes.
std::string file_digest(const std::string& path);

/// Everything that changes an episode's result (not the thresholds above the lowest one, the
/// thread count, the sharding or the output paths).
json run_config(const SweepSettings& s);

struct WorkItem {
  std::string difficulty;
  int scene = 0;
  std::string method;          ///< a push method, or "baseline" (no pushes)
  float threshold = 0.0f;      ///< the threshold the episode runs at
  bool per_threshold = false;  ///< the method depends on the threshold: file name carries it
  bool rerun = false;          ///< also rerun the scene's step 0 without pushes (one item per scene)

  /// <out>/episodes/<difficulty>/scene_NNN/<method>[_tX].json
  std::string path(const std::string& out) const;
};

/// The scene seed: the same for every method (and independent of the sharding).
std::uint64_t scene_seed(std::uint64_t seed, const std::string& difficulty, int scene);

/// Every item of the sweep, in the fixed order that --shard splits.
std::vector<WorkItem> work_items(const SweepSettings& s);

struct RunSummary {
  std::size_t items = 0, skipped = 0, ran = 0;
  double wall_seconds = 0.0;
};

/// Runs (this shard of) the sweep, skipping finished items; writes <out>/config.json first.
RunSummary run_sweep(const SweepSettings& s);

}  // namespace clutterest_experiment
