#pragma once
// What an experiment episode records (episode.hpp runs one): per step and per true object the
// Chamfer distance, visibility and uncertainty, plus what the prefix rule (policies.hpp:
// stop_step) needs to cut a recorded run at a higher threshold or a smaller push budget.

#include <algorithm>
#include <chrono>
#include <concepts>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "clutterest/core/timing.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/interaction/strategy.hpp"
#include "clutterest/eval/scoring.hpp"
#include "clutterest/explore/world.hpp"
#include "clutterest/interaction/strategy.hpp"
#include "clutterest/objects/object_model.hpp"

namespace clutterest_experiment {

using clutterest::Cloud;
using clutterest::Pose;

using clutterest::GroundTruthWorld;

/// How a strategy's choices depend on the stop rule's threshold (see "Prefix rule").
/// How a method's candidates depend on the threshold: each strategy declares it
/// (clutterest::ThresholdDependence, interaction/strategy.hpp).
using ThresholdRule = clutterest::ThresholdDependence;

const char* to_string(ThresholdRule r);

struct EpisodeSettings {
  Eigen::Index truth_points = 16384;  ///< points sampled on each true mesh (estimates resampled to it)
  std::uint64_t truth_seed = 0;       ///< object k's samples: derive_seed(truth_seed, k)
  double missing_cap = 0.10;          ///< m: see ScoringSettings
  double better_tolerance = 1e-4;     ///< m: see ScoringSettings
  bool visibility = true;             ///< measure every object's visible fraction at every step
  ThresholdRule rule = ThresholdRule::independent;
  int chamfer_threads = 1;
  /// Non-empty: run_episode also writes the episode's viewer page <viewer_dir>/<viewer_name>
  /// (docs/viewer.md); the explorer must keep its maps (Explorer::Settings::keep_maps) for the
  /// map plane. Output only: the episode's record is the same either way.
  std::string viewer_dir;
  std::string viewer_name = "viewer.html";
  std::string viewer_title;
};

/// One true object at one step.
struct ObjectStep {
  double cd = std::numeric_limits<double>::quiet_NaN();     ///< m, chamfer mean (or the penalty)
  double cd_sq = std::numeric_limits<double>::quiet_NaN();  ///< m^2, chamfer mean squared
  bool visible = false;                                     ///< an estimate covers it in this observation
  bool off_table = false;                                   ///< it has left the table (scores its step-0 CD)
  clutterest::ScoreState state = clutterest::ScoreState::missing;
  double visible_fraction = std::numeric_limits<double>::quiet_NaN();  ///< eval/occlusion.hpp
  float uncertainty = std::numeric_limits<float>::quiet_NaN();         ///< its estimate's mean (visible only)
};

/// One perception-action cycle, reduced to what evaluation and the prefix rule need.
struct StepRecord {
  std::vector<ObjectStep> objects;       ///< one per true object
  std::vector<float> means;              ///< per estimate: mean uncertainty (Eq. (8), stop rule)
  std::vector<std::uint8_t> pushable;    ///< per estimate: budget left and a non-empty footprint
  int accepted = -1;                     ///< index of the executed candidate in the ranked list
  int candidates = 0;                    ///< length of the ranked list
  std::string stop = "none";             ///< the recorded run's stop reason at this step
  std::optional<clutterest::Push> push;  ///< the push sent (after the feasibility check)
  std::string status;                    ///< the world's outcome ("" when no push)
  int pushed_off = 0;                    ///< objects that left the table during this push
  int fallbacks = 0;                     ///< estimates that were the shape estimator's fallback (the prism)
  // What the push did (docs/reproduction.md, "Where the advantage comes from"); defaults when no push.
  int target = -1;     ///< the true object the push was aimed at (its estimate's mask id - 1), -1 unknown
  float shift = 0.0f;  ///< m: how far the checker moved the sent push's start back
  int moved = -1;      ///< objects that moved (> 5 mm or > 5 degrees) before the next observation; -1 no push
  int mean_ties = 0;   ///< other pushable estimates whose mean uncertainty equals the target's (Eq. (8) ties)
  int max_ties = 0;    ///< pixels of the target's footprint at its maximum uncertainty (Eq. (9) start), 0 no push
  int min_ties = 0;    ///< ... at its minimum (Eq. (9) direction)
  double scene_cd = std::numeric_limits<double>::quiet_NaN();  ///< m: all estimates vs all truth
  double scene_cd_sq = std::numeric_limits<double>::quiet_NaN();
  // Masks from depth alone (run_experiment --segmentation auto) against the renderer's; -1 with
  // the renderer's own masks.
  int segments = -1;         ///< segments in this view
  int unmatched = -1;        ///< segments no true object matches at IoU >= 0.5 (scene points only)
  int over_segmented = -1;   ///< true objects split over two or more segments
  int under_segmented = -1;  ///< true objects merged into one segment with another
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

/// Per evaluated object: CD before (step 0) and after (the stop step), and the motions.
struct Outcome {
  std::vector<double> before, after, before_sq, after_sq;  ///< per evaluated object
  std::vector<double> isolated;                            ///< per evaluated object (NaN when not computed)
  std::vector<double> floor;                               ///< per evaluated object: the oracle floor (m)
  std::vector<std::uint8_t> visible_start;                 ///< per evaluated object: estimated in the first view
  std::vector<int> objects;                                ///< their true-object indices
  int stop = 0;                                            ///< the stop step
  int motions = 0;                                         ///< pushes sent to the world (= stop)
  int executed = 0;                                        ///< of which the world executed
  int off_table = 0;                                       ///< evaluated objects off the table at the stop step
};

/// The outcome of the recorded run cut at `threshold` and `total` (stop_step).
Outcome outcome_at(const EpisodeRecord& rec, float threshold, int total);

namespace detail {

using clutterest::seconds_since;  // core/timing.hpp

}  // namespace detail

}  // namespace clutterest_experiment
