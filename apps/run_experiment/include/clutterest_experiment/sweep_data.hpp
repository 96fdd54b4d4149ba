#pragma once
// The episodes of a finished sweep (one or several shard directories), read back and looked up
// by difficulty, scene, method and threshold: what the report aggregates.

#include <map>
#include <string>
#include <vector>

#include "clutterest_experiment/episode_file.hpp"

namespace clutterest_experiment {

/// All episodes of a sweep, by difficulty and scene.
struct SweepData {
  json config;  ///< config.json of the (first) source directory
  std::vector<float> thresholds;
  std::string key;
  /// [difficulty][scene][method or method_tX] -> episode
  std::map<std::string, std::map<int, std::map<std::string, EpisodeFile>>> episodes;
  std::vector<std::string> warnings;
};

/// The episode's key within its scene: the method, with "_t<threshold>" for threshold-dependent ones.
std::string record_name(const EpisodeFile& f);

/// Reads the episodes under each directory's episodes/ (all must share the run key). When `into`
/// is not empty, files not yet there are copied into <into>/episodes (the merge step).
SweepData load_sweep(const std::vector<std::string>& dirs, const std::string& into = "");

/// The baseline episode of a scene: its own, or any method's (step 0 is shared).
const EpisodeRecord* baseline_of(const std::map<std::string, EpisodeFile>& methods);

/// One method's episode of a scene at a threshold (nullptr when not run).
const EpisodeRecord* record_of(const std::map<std::string, EpisodeFile>& methods, const std::string& method,
                               float threshold);

/// The outcome of `method` on a scene at `threshold` and `total` (Baseline: no push).
Outcome scene_outcome(const EpisodeRecord& rec, const std::string& method, float threshold, int total);

/// Methods present in the data, in the canonical order (baseline first when any episode exists).
std::vector<std::string> methods_in(const SweepData& d, const std::vector<std::string>& wanted);

/// The difficulties present in the data, in the canonical order.
std::vector<std::string> difficulties_in(const SweepData& d);

/// The scene difficulties a table column pools ("pooled": Table I's 10-20 objects).
std::vector<std::string> pooled_of(const std::string& column);

}  // namespace clutterest_experiment
