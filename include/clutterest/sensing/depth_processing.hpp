#pragma once
// What a noisy camera's frame goes through before the partial clouds are cut from it: the depth
// completion inside masks (depth_completion.hpp: pixels the sensor lost, from the surface seen
// around them), then the depth smoothing inside masks (depth_filter.hpp). Both read the frame's
// own masks, given or segmented; either may be off.

#include <optional>

#include "clutterest/sensing/depth_completion.hpp"
#include "clutterest/sensing/depth_filter.hpp"
#include "clutterest/sensing/observation.hpp"

namespace clutterest {

struct DepthProcessing {
  std::optional<SegmentDepthCompletion> completion;
  std::optional<SegmentDepthFilter> filter;

  bool empty() const { return !completion && !filter; }
  void validate() const {
    if (completion) completion->validate();
    if (filter) filter->validate();
  }

  /// Completes, then smooths, `obs.depth` inside `obs.mask` (which gains the completion's claimed
  /// band pixels). `stats`: the completion's counts (untouched without one).
  void apply(Observation& obs, DepthCompletionStats* stats = nullptr) const {
    validate();
    if (completion) (*completion)(obs.depth, obs.mask, stats);
    if (filter) obs.depth = (*filter)(obs.depth, obs.mask);
  }

  /// The programs' rule: completion when asked, the filter at `filter_radius` px (negative:
  /// 4 px when the sensor is noisy, off for exact depth). Masks segmented from the depth leave
  /// every lost pixel outside them: there the completion claims those within 1 px of one segment
  /// (docs/sensor.md: 73 % of such claims are the segment's object on hard scenes).
  static DepthProcessing for_sensor(bool noisy, int filter_radius, bool complete, bool segmented = false) {
    DepthProcessing p;
    const int radius = filter_radius >= 0 ? filter_radius : (noisy ? 4 : 0);
    if (radius > 0) {
      p.filter.emplace();
      p.filter->radius = radius;
    }
    if (complete) {
      p.completion.emplace();
      if (segmented) p.completion->band = 1;
    }
    p.validate();
    return p;
  }
};

}  // namespace clutterest
