#pragma once
// Depth smoothing inside instance masks, for the partial clouds of a noisy sensor
// (docs/sensor.md): every object pixel becomes the mean of the valid depths in a (2r + 1)^2
// window that belong to the same instance and lie within `max_step` of its own depth. No depth
// of one instance or of the table enters another's, so the boundaries between objects stay where
// the masks put them, and a depth edge inside an instance (a wall seen at a slant) is kept by the
// step gate. Pixels without an instance (id 0) and invalid depths are copied unchanged.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "clutterest/core/error.hpp"
#include "clutterest/core/image.hpp"

namespace clutterest {

struct SegmentDepthFilter {
  int radius = 4;          ///< px: the window is (2 radius + 1)^2; 0 = copy
  float max_step = 0.01f;  ///< m: neighbours further than this from the pixel's depth are left out
  float min_depth = 0.0f;  ///< m: depths at or below are invalid (no return)

  void validate() const {
    CLUTTEREST_CHECK(radius >= 0 && radius <= 32,
                     "SegmentDepthFilter: radius must be in [0, 32] px, got " + std::to_string(radius));
    CLUTTEREST_CHECK(max_step > 0 && std::isfinite(max_step), "SegmentDepthFilter: max_step must be positive");
    CLUTTEREST_CHECK(min_depth >= 0 && std::isfinite(min_depth), "SegmentDepthFilter: min_depth must be >= 0");
  }

  DepthImage operator()(const DepthImage& depth, const InstanceMask& mask) const {
    validate();
    CLUTTEREST_CHECK(mask.width == depth.width && mask.height == depth.height,
                     "SegmentDepthFilter: mask is " + std::to_string(mask.width) + " x " + std::to_string(mask.height) +
                         ", depth " + std::to_string(depth.width) + " x " + std::to_string(depth.height));
    DepthImage out = depth;
    auto valid = [&](float d) { return std::isfinite(d) && d > min_depth; };
    for (int v = 0; v < depth.height; ++v) {
      for (int u = 0; u < depth.width; ++u) {
        const std::uint16_t id = mask(u, v);
        const float d0 = depth(u, v);
        if (id == 0 || !valid(d0) || radius == 0) continue;
        double sum = 0.0;
        int n = 0;
        for (int y = std::max(0, v - radius); y <= std::min(depth.height - 1, v + radius); ++y) {
          for (int x = std::max(0, u - radius); x <= std::min(depth.width - 1, u + radius); ++x) {
            const float d = depth(x, y);
            if (mask(x, y) != id || !valid(d) || std::abs(d - d0) > max_step) continue;
            sum += d;
            ++n;
          }
        }
        out(u, v) = static_cast<float>(sum / n);  // n >= 1: the pixel itself
      }
    }
    return out;
  }
};

}  // namespace clutterest
