#pragma once
// Instance segmentation as a policy: a Segmenter maps one Observation to an InstanceMask
// (0 = background, 1..N = objects). The renderer's masks are one policy (GivenMasks); a real
// RGB-D camera needs one that reads the depth alone (pcl/segmentation.hpp). Plug-in point:
//   obs.mask = segmenter(obs);

#include <algorithm>
#include <concepts>
#include <cstdint>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/image.hpp"
#include "clutterest/sensing/observation.hpp"

namespace clutterest {

template <class S>
concept Segmenter = requires(S& segmenter, const Observation& obs) {
  { segmenter(obs) } -> std::convertible_to<InstanceMask>;
};

/// The masks that came with the observation (the renderer's ground truth in simulation).
struct GivenMasks {
  InstanceMask operator()(const Observation& obs) const {
    CLUTTEREST_CHECK(obs.mask.width == obs.depth.width && obs.mask.height == obs.depth.height,
                     "GivenMasks: the observation's mask is " + std::to_string(obs.mask.width) + " x " +
                         std::to_string(obs.mask.height) + ", its depth " + std::to_string(obs.depth.width) + " x " +
                         std::to_string(obs.depth.height));
    return obs.mask;
  }
};

static_assert(Segmenter<GivenMasks>);

/// Renumbers the ids of `mask` to 1..N by decreasing pixel count (ties: smaller old id first);
/// ids with fewer than `min_pixels` pixels become 0. Returns N.
inline int relabel_by_size(InstanceMask& mask, std::size_t min_pixels = 1) {
  std::vector<std::size_t> count(65536, 0);
  for (const std::uint16_t id : mask.data) ++count[id];
  std::vector<int> ids;
  for (int id = 1; id < 65536; ++id) {
    if (count[static_cast<std::size_t>(id)] >= std::max<std::size_t>(min_pixels, 1)) ids.push_back(id);
  }
  std::stable_sort(ids.begin(), ids.end(), [&](int a, int b) {
    return count[static_cast<std::size_t>(a)] > count[static_cast<std::size_t>(b)];
  });
  std::vector<std::uint16_t> to(65536, 0);
  for (std::size_t k = 0; k < ids.size(); ++k) to[static_cast<std::size_t>(ids[k])] = static_cast<std::uint16_t>(k + 1);
  for (std::uint16_t& id : mask.data) id = to[id];
  return static_cast<int>(ids.size());
}

}  // namespace clutterest
