#pragma once
// SegmentingWorld: a World seen through a Segmenter (sensing/segmenter.hpp): every observation's
// masks are replaced by the segmenter's, computed from the frame alone (e.g. PclDepthSegmenter on
// the depth image), so the loop runs as it would on a real camera. For scoring, each observation
// also keeps the map from a segment id to the world's own object id (the renderer's masks in
// simulation): one-to-one by IoU >= 0.5 (eval/segmentation.hpp); 0 = the segment matches none.
// With `processing` set, the explorer also sees the depth completed and smoothed inside each
// segment (sensing/depth_processing.hpp), for a noisy sensor. Per observation it also counts the
// segmentation's errors against those masks (`scores`: over- and under-segmented objects,
// segments that match nothing). Over a GroundTruthWorld it is one itself (the truth passes through).

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "clutterest/eval/segmentation.hpp"
#include "clutterest/explore/world.hpp"
#include "clutterest/sensing/depth_processing.hpp"
#include "clutterest/sensing/segmenter.hpp"

namespace clutterest_app {

template <clutterest::World W, clutterest::Segmenter S>
struct SegmentingWorld {
  SegmentingWorld(W& w, S s) : world(w), segmenter(std::move(s)) {}
  W& world;
  S segmenter;
  double min_iou = 0.5;
  clutterest::DepthProcessing processing;             ///< completion and smoothing inside each segment
  std::vector<std::vector<int>> object_of_segment;    ///< per observation: segment id -> world id (0 = none)
  std::vector<clutterest::SegmentationScore> scores;  ///< per observation: the segments against the world's masks

  clutterest::Observation observe() {
    clutterest::Observation obs = world.observe();
    clutterest::InstanceMask segments = segmenter(obs);
    object_of_segment.push_back(clutterest::matched_truth_ids(segments, obs.mask, min_iou));
    scores.push_back(clutterest::score_segmentation(segments, obs.mask));
    obs.mask = std::move(segments);
    processing.apply(obs);
    return obs;
  }
  clutterest::PushOutcome execute(const clutterest::Push& push) { return world.execute(push); }

  int num_objects() const requires clutterest::GroundTruthWorld<W> { return world.num_objects(); }
  const clutterest::ObjectModel& model(int i) const requires clutterest::GroundTruthWorld<W> { return world.model(i); }
  clutterest::Pose pose(int i) const requires clutterest::GroundTruthWorld<W> { return world.pose(i); }
  bool off_table(int i) const requires clutterest::GroundTruthWorld<W> { return world.off_table(i); }

  /// Per observation: segment id -> world id (0 = none), and the segments' scores.
  const std::vector<std::vector<int>>* segment_objects() const { return &object_of_segment; }
  const std::vector<clutterest::SegmentationScore>* segment_scores() const { return &scores; }

  /// The world's id of segment `id` at observation `s` (0 = none).
  int object_of(std::size_t s, int id) const {
    CLUTTEREST_CHECK(s < object_of_segment.size(), "SegmentingWorld: no observation " + std::to_string(s));
    const std::vector<int>& to = object_of_segment[s];
    return id >= 0 && static_cast<std::size_t>(id) < to.size() ? to[static_cast<std::size_t>(id)] : 0;
  }
};

}  // namespace clutterest_app
