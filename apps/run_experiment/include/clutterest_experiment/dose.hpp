#pragma once
// The dose-response (docs/reproduction.md, "Dose-response"): does the paired advantage of A over B
// grow with occlusion, as the paper predicts? Per scene, x = its occlusion at step 0 (1 - the mean
// visible fraction of its evaluated objects, eval/occlusion.hpp) and y = A - B, the difference of
// the scene's mean CD after k pushes (mm); the least-squares slope of y on x with a percentile
// bootstrap interval that resamples scenes within each occlusion level (eval/statistics.hpp).
// A negative slope: the more occluded the scene, the more A leads.

#include <string>
#include <vector>

#include "clutterest/eval/statistics.hpp"
#include "clutterest_experiment/sweep_data.hpp"

namespace clutterest_experiment {

struct DoseResponse {
  struct Level {
    std::string difficulty;
    std::size_t scenes = 0;
    double occlusion = 0.0;     ///< mean over its scenes
    clutterest::Interval diff;  ///< pooled CD of A - B (m), paired, 95 %
    double cd_b = 0.0;          ///< pooled CD of B (m)
  };
  std::string a, b;
  int k = 0;
  std::vector<Level> levels;
  std::vector<double> occlusion;  ///< per scene
  std::vector<double> diff_mm;    ///< per scene: A - B, mm
  std::vector<int> level_of;      ///< per scene: index into levels
  clutterest::LinearFit fit;      ///< diff_mm = intercept + slope * occlusion
  clutterest::Interval slope;     ///< mm per unit occlusion, 95 %
};

/// A - B at budget k over the scenes of `levels` (difficulties, in the order given) where both ran.
DoseResponse dose_response(const SweepData& d, const std::string& a, const std::string& b, int k,
                           const std::vector<std::string>& levels, std::uint64_t seed, int resamples);

/// Its markdown section (a table per level, the slope, and every scene's point).
std::string dose_markdown(const DoseResponse& r);

}  // namespace clutterest_experiment
