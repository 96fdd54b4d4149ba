#pragma once
// The prefix rule (below) on a recorded episode: where the same run would have stopped with a
// higher threshold or a smaller push budget. Records only: the sweep's report and data loaders
// include this, not the explorer's policies (policies.hpp).

#include <string>

#include "clutterest/core/error.hpp"
#include "clutterest/interaction/strategy.hpp"
#include "clutterest_experiment/records.hpp"

namespace clutterest_experiment {

// Prefix rule. The estimators are seeded per track (an unchanged view keeps its estimate), and the
// world is deterministic, so two runs that make the same decisions up to step s are identical up to step s. With a higher
// threshold t (or a smaller total budget) a run makes the same decision as the recorded one at
// every step until it stops, where it stops if
//   - every object's mean uncertainty is below t (all_certain), or the step index reaches the total
//     budget (total_budget), or the recorded run stopped there;
//   - for strategies whose candidate list is filtered by the threshold (UncertaintyGuidedPush: the
//     uncertain objects sorted by decreasing mean, so the list at t is a prefix of the list at the
//     lower threshold): the executed candidate was not within that prefix (the run at t had no
//     such candidate: no_feasible_push / no_candidates).
// Strategies whose candidates depend on the threshold in any other way (RandomPush with
// only_uncertain) are ThresholdRule::dependent: run them once per threshold.

/// The step at which the recorded run would have stopped with `threshold` (>= the recorded one)
/// and a total budget `total` (<= the recorded one); see "Prefix rule" above.
inline int stop_step(const EpisodeRecord& rec, float threshold, int total) {
  CLUTTEREST_CHECK(!rec.steps.empty(), "stop_step: the episode has no steps");
  CLUTTEREST_CHECK(rec.rule != ThresholdRule::dependent || threshold == rec.threshold,
                   "stop_step: method '" + rec.method + "' depends on the threshold; it was recorded at " +
                       std::to_string(rec.threshold) + ", not " + std::to_string(threshold));
  CLUTTEREST_CHECK(threshold >= rec.threshold, "stop_step: threshold " + std::to_string(threshold) +
                                                   " is below the recorded run's " + std::to_string(rec.threshold));
  CLUTTEREST_CHECK(total >= 0 && total <= rec.total, "stop_step: total budget " + std::to_string(total) +
                                                         " is outside [0, " + std::to_string(rec.total) + "]");
  clutterest::PushBudget budget;
  budget.total = total;
  budget.threshold = threshold;
  const int last = static_cast<int>(rec.steps.size()) - 1;
  for (int j = 0; j < last; ++j) {
    const StepRecord& s = rec.steps[static_cast<std::size_t>(j)];
    if (clutterest::stop_reason(s.means, j, budget) != clutterest::StopReason::none) return j;
    if (!s.push) return j;
    if (rec.rule == ThresholdRule::sorted_prefix) {
      int n_t = 0;
      for (std::size_t e = 0; e < s.means.size(); ++e) n_t += s.pushable[e] && s.means[e] >= threshold;
      if (s.accepted >= n_t) return j;
    }
  }
  return last;
}

}  // namespace clutterest_experiment
