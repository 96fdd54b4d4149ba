#pragma once
// Aggregation of a sweep (the paper's Sec. IV): per row (difficulty, method, threshold), pooled
// over the evaluated objects (every object on the table at step 0, eval/scoring.hpp) of all its
// scenes:
//   cd_mean          mean Chamfer distance (m) after the interactions (the stop step), with its
//                    95 % bootstrap interval over scenes (cd_ci_lo, cd_ci_hi; eval/statistics.hpp)
//   cd_visible_mean  the same over the objects visible at step 0 only (no penalty in it)
//   cd_floor_mean    the oracle floor of those objects (two samplings of the truth)
//   cd_sq_mean       mean of the squared-distance Chamfer variant (m^2)
//   better_rate      share of objects whose CD dropped by more than 0.1 mm, Eq. (10)
//   motions          mean pushes per scene
//   visible_fraction mean visible fraction at step 0, and the share of objects below 0.25
//   cd_minus_baseline, cd_minus_random  paired differences of cd_mean on the same scenes, with
//                    their 95 % bootstrap intervals (the scenes resampled together)
//   cd_minus_twin    the same against the method's memory twin (memory_twin), when it ran
// Baseline is step 0 (no push): after = before, better rate 0, 0 motions.

#include <cmath>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "clutterest/eval/occlusion.hpp"
#include "clutterest/eval/scoring.hpp"
#include "clutterest/eval/statistics.hpp"
#include "clutterest_experiment/records.hpp"
#include "clutterest_experiment/sweep_data.hpp"

namespace clutterest_experiment {

/// Pooled statistics of several scene outcomes.
struct Stats {
  static constexpr double kBetterTolerance = clutterest::ScoringSettings{}.better_tolerance;
  int scenes = 0;
  std::size_t objects = 0;
  double cd_before = 0.0, cd = 0.0, cd_sq = 0.0, better = 0.0, motions = 0.0, executed = 0.0;
  double isolated = 0.0, floor = 0.0, seen_cd = 0.0;
  std::size_t isolated_n = 0, floor_n = 0, seen_n = 0;
  int off_table = 0;
  std::vector<clutterest::SceneSum> per_scene;  ///< CD after, per scene (intervals)
  std::vector<double> visible;                  ///< visible fraction at step 0, per object

  void add(const Outcome& o, const std::vector<double>& visible_start = {});
  double n() const { return objects ? static_cast<double>(objects) : std::nan(""); }
  double cd_mean() const { return cd / n(); }
  double cd_sq_mean() const { return cd_sq / n(); }
  double cd_before_mean() const { return cd_before / n(); }
  /// Mean CD of the objects estimated alone (over those with a score).
  double isolated_mean() const { return isolated_n ? isolated / static_cast<double>(isolated_n) : std::nan(""); }
  double floor_mean() const { return floor_n ? floor / static_cast<double>(floor_n) : std::nan(""); }
  double visible_cd_mean() const { return seen_n ? seen_cd / static_cast<double>(seen_n) : std::nan(""); }
  clutterest::Interval cd_interval() const { return clutterest::bootstrap_pooled_mean(per_scene, 20240607u); }
  clutterest::OcclusionSummary visibility() const { return clutterest::summarize_visibility(visible, 0.25); }
  double better_rate() const { return better / n(); }
  double motions_mean() const { return scenes ? motions / scenes : std::nan(""); }
  double executed_mean() const { return scenes ? executed / scenes : std::nan(""); }
};

/// One scene's pair: A's and B's records cut at `threshold` and budget k, and their per-object CD
/// sums (the paired tests and the dose-response read scenes through it).
struct PairedScene {
  const EpisodeRecord* ra = nullptr;
  Outcome oa, ob;
  clutterest::SceneSum sa, sb;
};
/// The pair of a scene, or nothing when A or B did not run there.
std::optional<PairedScene> paired_scene(const std::map<std::string, EpisodeFile>& eps, const std::string& a,
                                        const std::string& b, float threshold, int k);

/// Per evaluated object of `o`: its visible fraction at step 0.
std::vector<double> start_visibility(const EpisodeRecord& rec, const Outcome& o);

struct Row {
  std::string difficulty, method;
  float threshold = 0.0f;
  Stats stats;
};

/// One row per (difficulty, method, threshold).
std::vector<Row> aggregate(const SweepData& d, const std::vector<std::string>& methods, int total);

/// Paired difference a - b of the pooled CD after the interactions, over the scenes where both
/// ran, with its 95 % bootstrap interval (the scenes resampled together; eval/statistics.hpp).
clutterest::Interval paired_cd(const SweepData& d, const std::string& column, const std::string& a,
                               const std::string& b, float threshold, int total);

/// The columns of the paired tables: "pooled" (when a bin difficulty ran), then each difficulty.
std::vector<std::string> paired_columns(const std::vector<std::string>& diffs);

/// CD after k pushes (k = 0..total) at the lowest threshold: the trade-off curve (prefix rule).
struct CurvePoint {
  std::string difficulty, method;
  int budget = 0;
  Stats stats;
};
/// One point per (difficulty, push method, budget k) of the methods that are not threshold-dependent.
std::vector<CurvePoint> tradeoff(const SweepData& d, const std::vector<std::string>& methods, int total);

/// How well the step-0 uncertainty predicts error and occlusion (docs/uncertainty.md), per
/// difficulty over the objects estimated at step 0 of every scene's baseline episode (the first
/// method's when there is no baseline): Spearman's rho of the object's mean uncertainty against
/// its CD, the AUROC of the uncertainty for "visible fraction < 0.5", and the median uncertainty
/// of the objects at least 0.9 visible.
struct UncertaintyDiagnostics {
  std::size_t objects = 0, occluded = 0, visible = 0;
  double spearman_cd = std::nan(""), auroc_occluded = std::nan(""), median_visible = std::nan("");
  /// Over every push of every episode: objects estimated before and after it whose visible
  /// fraction rose by >= 0.2, and the share of them whose uncertainty fell.
  std::size_t revealed = 0;
  double revealed_fell = std::nan("");
};

/// The diagnostics of one table column (a difficulty or "pooled").
UncertaintyDiagnostics uncertainty_diagnostics(const SweepData& d, const std::string& column);

}  // namespace clutterest_experiment
