#pragma once
// The record of the perception-action loop (ExplorationStep, ExplorationResult) and the matching
// of objects across steps that gives the tracks.
//
// Per-object budgets need to know which object of a new observation is which object of the
// previous one (mask ids need not be stable). Objects are matched to the previous step's by the
// overlap of their visible pixels in the height map (IoU >= match_iou, greedy, best first), the
// rest by x-y centroid distance (<= match_distance, greedy, nearest first); unmatched objects
// start new tracks with no pushes. The matching is used only for the push counts.

#include <algorithm>
#include <cstddef>
#include <optional>
#include <tuple>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/estimate/estimate.hpp"
#include "clutterest/explore/world.hpp"
#include "clutterest/interaction/feasibility.hpp"
#include "clutterest/interaction/strategy.hpp"
#include "clutterest/uncertainty/map.hpp"

namespace clutterest {

/// One perception-action cycle.
struct ExplorationStep {
  int index = 0;
  std::vector<ObjectEstimate> estimates;  ///< one per object in the observation
  HeightMap heights;                      ///< empty images unless keep_maps
  UncertaintyMap uncertainty;             ///< images empty unless keep_maps; objects always kept
  std::vector<float> object_uncertainty;  ///< per estimate, mean over its footprint
  std::vector<int> tracks;                ///< per estimate: track id (stable across steps)
  std::vector<int> push_counts;           ///< per estimate: pushes before this step
  std::vector<Push> candidates;           ///< the strategy's ranked list
  std::vector<FeasibilityResult> checks;  ///< one per candidate examined, in order
  std::optional<Push> push;               ///< the push sent to the world (after the checks)
  std::optional<PushOutcome> outcome;     ///< what the world reported
  StopReason stop = StopReason::none;     ///< set on the last step only
};

struct ExplorationResult {
  std::vector<ExplorationStep> steps;
  StopReason stop = StopReason::none;
  int pushes = 0;    ///< pushes sent to the world
  int executed = 0;  ///< of which the world reported `executed`

  const ExplorationStep& last() const {
    CLUTTEREST_CHECK(!steps.empty(), "exploration result has no steps");
    return steps.back();
  }
};

/// Matches the current objects to the previous ones (see the file comment). Returns, per
/// current object, the index of the matched previous object or -1.
inline std::vector<int> match_objects(const HeightMap& prev_map, const std::vector<ObjectEstimate>& prev,
                                      const HeightMap& cur_map, const std::vector<ObjectEstimate>& cur, float min_iou,
                                      float max_distance) {
  const std::size_t np = prev.size(), nc = cur.size();
  std::vector<int> match(nc, -1);
  if (np == 0 || nc == 0) return match;
  std::vector<int> overlap(np * nc, 0), area_p(np, 0), area_c(nc, 0);
  const bool same_grid = prev_map.instance.width == cur_map.instance.width &&
                         prev_map.instance.height == cur_map.instance.height && !cur_map.instance.empty();
  if (same_grid) {
    for (std::size_t i = 0; i < cur_map.instance.data.size(); ++i) {
      const int a = prev_map.instance.data[i], b = cur_map.instance.data[i];
      if (a > 0 && static_cast<std::size_t>(a) <= np) ++area_p[a - 1];
      if (b > 0 && static_cast<std::size_t>(b) <= nc) ++area_c[b - 1];
      if (a > 0 && b > 0 && static_cast<std::size_t>(a) <= np && static_cast<std::size_t>(b) <= nc) {
        ++overlap[(a - 1) * nc + (b - 1)];
      }
    }
  }
  std::vector<std::tuple<float, std::size_t, std::size_t>> pairs;
  for (std::size_t p = 0; p < np; ++p) {
    for (std::size_t c = 0; c < nc; ++c) {
      const int inter = overlap[p * nc + c];
      if (inter == 0) continue;
      const float iou = static_cast<float>(inter) / static_cast<float>(area_p[p] + area_c[c] - inter);
      if (iou >= min_iou) pairs.emplace_back(-iou, p, c);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> used(np, false);
  for (const auto& [neg, p, c] : pairs) {
    if (used[p] || match[c] >= 0) continue;
    used[p] = true, match[c] = static_cast<int>(p);
  }
  pairs.clear();
  for (std::size_t p = 0; p < np; ++p) {
    if (used[p]) continue;
    for (std::size_t c = 0; c < nc; ++c) {
      if (match[c] >= 0) continue;
      const float d = (prev[p].frame.centroid.head<2>() - cur[c].frame.centroid.head<2>()).norm();
      if (d <= max_distance) pairs.emplace_back(d, p, c);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  for (const auto& [d, p, c] : pairs) {
    if (used[p] || match[c] >= 0) continue;
    used[p] = true, match[c] = static_cast<int>(p);
  }
  return match;
}

}  // namespace clutterest
