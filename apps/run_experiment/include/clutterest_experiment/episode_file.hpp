#pragma once
// One episode file of a sweep (<out>/episodes/<difficulty>/scene_NNN/<method>.json): the
// episode's record with the scene it came from, the sweep's run key and its timings.

#include <cstdint>
#include <limits>
#include <string>

#include "clutterest_app/json.hpp"
#include "clutterest_experiment/records.hpp"

namespace clutterest_experiment {

using clutterest_app::number_or_null;
using nlohmann::json;

/// An episode with where it came from.
struct EpisodeFile {
  std::string key;
  std::string difficulty;
  int scene = 0;
  std::uint64_t scene_seed = 0;
  bool scene_settled = true;
  int scene_off_table = 0;
  double scene_seconds = 0.0;
  double scene_cpu_seconds = 0.0;
  std::size_t estimated = 0, reused = 0;  ///< shape estimates computed / reused (estimate_cache.hpp)
  /// The first episode of each scene only: the same loop rerun for one step with the push withheld (nothing
  /// moves) and no estimate cache: its better rate (must be 0) and the largest |CD change| (m).
  double rerun_better_rate = std::numeric_limits<double>::quiet_NaN();
  double rerun_max_cd_change = std::numeric_limits<double>::quiet_NaN();
  EpisodeRecord record;
};

/// The number of a JSON value, NaN for null.
double number_from(const json& j);
/// The inverse of to_string(ThresholdRule); throws clutterest::Error for an unknown name.
ThresholdRule rule_from_string(const std::string& s);

json to_json(const EpisodeFile& f);
/// Parses an episode file's JSON; `where` names it in the error messages.
EpisodeFile episode_from_json(const json& j, const std::string& where);
EpisodeFile read_episode(const std::string& path);
/// True when `path` holds a finished episode with run key `key`.
bool episode_done(const std::string& path, const std::string& key);

}  // namespace clutterest_experiment
