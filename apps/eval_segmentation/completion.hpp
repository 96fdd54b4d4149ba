#pragma once
// eval_segmentation --completion: the depth completion inside masks (sensing/depth_completion.hpp)
// measured against the renderer's exact depth, per frame of a realistic sensor.

#include <vector>

#include "clutterest/core/image.hpp"
#include "clutterest/sensing/depth_completion.hpp"
#include "clutterest_app/json.hpp"

namespace eval_segmentation {

/// What the completion did on the frames measured so far.
struct CompletionScore {
  long object_lost = 0;                 ///< object pixels (renderer's masks) without a return
  long filled = 0;                      ///< of them filled, with the renderer's masks
  std::vector<double> error;            ///< |filled - exact| per filled pixel, metres
  long in_front = 0;                    ///< fills more than 4 mm in front of the exact depth
  long claimed = 0, claimed_right = 0;  ///< segmenter masks, band > 0: claimed pixels, of them the segment's object
  double ms = 0.0;                      ///< completion time over the frames (renderer's masks), ms
  int frames = 0;
};

/// Completes one frame twice: with the renderer's masks (`truth_mask`, band 0) and with the
/// segmenter's (`segments`, band `band`), and scores both against `exact`.
void score_completion(const clutterest::DepthImage& observed, const clutterest::DepthImage& exact,
                      const clutterest::InstanceMask& truth_mask, const clutterest::InstanceMask& segments, int band,
                      CompletionScore& score);

clutterest_app::json to_json(CompletionScore s);
void print(const CompletionScore& s);

}  // namespace eval_segmentation
