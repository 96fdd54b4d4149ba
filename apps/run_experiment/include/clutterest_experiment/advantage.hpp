#pragma once
// "Where the advantage comes from" (docs/reproduction.md): the guided push uses the uncertainty
// twice, to choose the target (Eq. (8)) and to aim the push on it (Eq. (9)). The controls of
// names.cpp replace either use by a random draw, so that on the same scenes
//   target effect = (Eq. (8) target) - (random target), at each aim;
//   aim effect    = (Eq. (9) aim, either reading) - (random aim), at each target;
// both paired per scene at equal motions. Beside them, what each method's pushes did: the target's
// visible fraction and CD before and after, the objects moved, the checker's shift of the start and
// the ties at the arg-max (StepRecord).

#include <string>
#include <vector>

#include "clutterest_experiment/sweep_data.hpp"

namespace clutterest_experiment {

/// Means over the pushes of one method (the recorded runs, the steps before the stop at
/// `threshold` and `total`) on the scenes of `column` (a difficulty or "pooled").
struct PushEffects {
  int pushes = 0, executed = 0;
  int targeted = 0;                                  ///< pushes with a known target still on the table after
  double visible_before = 0.0, visible_after = 0.0;  ///< the target's visible fraction
  double cd_before = 0.0, cd_after = 0.0;            ///< m, the target's CD
  double moved = 0.0;                                ///< objects moved per push
  double shift = 0.0;                                ///< m, the checker's shift of the start
  int shifted = 0;                                   ///< pushes whose start the checker moved
  int mean_tied = 0;                                 ///< pushes whose target tied with another at Eq. (8)'s arg-max
  double max_ties = 0.0, min_ties = 0.0;             ///< pixels at the target's maximum / minimum
};

PushEffects push_effects(const SweepData& d, const std::string& method, const std::string& column, float threshold,
                         int total);

/// The markdown section (empty when fewer than two cells of the design ran).
std::string advantage_markdown(const SweepData& d, const std::vector<std::string>& methods, int total);

}  // namespace clutterest_experiment
