#include "completion.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "clutterest/eval/segmentation.hpp"

namespace eval_segmentation {

using namespace clutterest;

void score_completion(const DepthImage& observed, const DepthImage& exact, const InstanceMask& truth_mask,
                      const InstanceMask& segments, int band, CompletionScore& score) {
  CLUTTEREST_CHECK(exact.width == observed.width && exact.height == observed.height &&
                       truth_mask.width == observed.width && segments.width == observed.width,
                   "score_completion: the frames differ in size");
  DepthImage d = observed;
  InstanceMask m = truth_mask;
  const auto t0 = std::chrono::steady_clock::now();
  SegmentDepthCompletion{}(d, m);
  score.ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ++score.frames;
  for (std::size_t i = 0; i < d.data.size(); ++i) {
    if (truth_mask.data[i] == 0 || observed.data[i] > 0.0f) continue;
    ++score.object_lost;
    if (!(d.data[i] > 0.0f)) continue;
    ++score.filled;
    score.error.push_back(std::abs(static_cast<double>(d.data[i]) - exact.data[i]));
    score.in_front += d.data[i] < exact.data[i] - 0.004f;
  }
  if (band <= 0) return;
  SegmentDepthCompletion claim;
  claim.band = band;
  DepthImage ds = observed;
  InstanceMask ms = segments;
  claim(ds, ms);
  const std::vector<int> truth_of = matched_truth_ids(segments, truth_mask, 0.5);
  for (std::size_t i = 0; i < ms.data.size(); ++i) {
    if (segments.data[i] != 0 || ms.data[i] == 0) continue;
    ++score.claimed;
    const std::size_t id = ms.data[i];
    score.claimed_right += id < truth_of.size() && truth_of[id] != 0 && truth_of[id] == truth_mask.data[i];
  }
}

namespace {
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}
}  // namespace

clutterest_app::json to_json(CompletionScore s) {
  return {{"object_pixels_lost", s.object_lost},
          {"filled", s.filled},
          {"filled_share", s.object_lost > 0 ? static_cast<double>(s.filled) / s.object_lost : 0.0},
          {"error_median_mm", quantile(s.error, 0.5) * 1e3},
          {"error_p90_mm", quantile(s.error, 0.9) * 1e3},
          {"error_max_mm", quantile(s.error, 1.0) * 1e3},
          {"in_front_4mm", s.in_front},
          {"claimed", s.claimed},
          {"claimed_right", s.claimed_right},
          {"ms_mean", s.frames > 0 ? s.ms / s.frames : 0.0}};
}

void print(const CompletionScore& s) {
  std::printf(
      "  completion (renderer's masks): %ld of %ld lost object pixels filled (%.1f %%), |error| median %.2f mm, "
      "p90 %.2f, max %.2f, %ld more than 4 mm in front; %.1f ms per frame\n",
      s.filled, s.object_lost, s.object_lost > 0 ? 100.0 * s.filled / s.object_lost : 0.0, quantile(s.error, 0.5) * 1e3,
      quantile(s.error, 0.9) * 1e3, quantile(s.error, 1.0) * 1e3, s.in_front, s.frames > 0 ? s.ms / s.frames : 0.0);
  if (s.claimed > 0 || s.claimed_right > 0)
    std::printf("  completion (segmenter's masks, band): %ld pixels claimed, %ld of them by the right object\n",
                s.claimed, s.claimed_right);
}

}  // namespace eval_segmentation
