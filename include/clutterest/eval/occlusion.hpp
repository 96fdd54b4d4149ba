#pragma once
// Occlusion in a top-down view (the dense-clutter protocol, docs/reproduction.md):
//   visible fraction of object k = its pixels in the heap's instance mask
//                                  / its pixels when rendered alone at the same pose,
// 0 for an object that is completely hidden, NaN for one that is out of view even alone.

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/image.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/sensing/camera.hpp"
#include "clutterest/sensing/rasterizer.hpp"

namespace clutterest {

/// Pixels per mask id (index = id) of `mask`, up to `max_id`.
inline std::vector<std::size_t> mask_pixel_counts(const InstanceMask& mask, int max_id) {
  CLUTTEREST_CHECK(max_id >= 0, "mask_pixel_counts: max_id must be >= 0");
  std::vector<std::size_t> n(static_cast<std::size_t>(max_id) + 1, 0);
  for (const std::uint16_t id : mask.data) {
    if (id <= max_id) ++n[id];
  }
  return n;
}

/// Visible fraction of every object (see the file comment). `world_meshes[k]` is object k where
/// it lies (an empty mesh: an object that is not in the scene, NaN), and it carries id
/// `mask_ids[k]` in `heap_mask` (k + 1 when empty, the rasteriser's convention). Each object is
/// rendered alone with `camera` and `settings` (the table drawn, as in the heap's image).
inline std::vector<double> visible_fractions(const Camera& camera, const std::vector<TriangleMesh>& world_meshes,
                                             const InstanceMask& heap_mask, std::vector<int> mask_ids = {},
                                             const RenderSettings& settings = {}) {
  camera.validate();
  CLUTTEREST_CHECK(heap_mask.width == camera.intrinsics.width && heap_mask.height == camera.intrinsics.height,
                   "visible_fractions: the mask is " + std::to_string(heap_mask.width) + " x " +
                       std::to_string(heap_mask.height) + ", the camera " + std::to_string(camera.intrinsics.width) +
                       " x " + std::to_string(camera.intrinsics.height));
  const std::size_t n = world_meshes.size();
  if (mask_ids.empty()) {
    for (std::size_t k = 0; k < n; ++k) mask_ids.push_back(static_cast<int>(k) + 1);
  }
  CLUTTEREST_CHECK(mask_ids.size() == n, "visible_fractions: need one mask id per mesh");
  int max_id = 0;
  for (const int id : mask_ids) {
    CLUTTEREST_CHECK(id >= 1 && id <= 65535, "visible_fractions: mask ids must be in [1, 65535]");
    max_id = std::max(max_id, id);
  }
  const std::vector<std::size_t> seen = mask_pixel_counts(heap_mask, max_id);
  std::vector<double> out(n, std::numeric_limits<double>::quiet_NaN());
  RenderedFrame alone;
  for (std::size_t k = 0; k < n; ++k) {
    if (world_meshes[k].num_faces() == 0) continue;
    render_into(alone, camera, {world_meshes[k]}, {}, settings);
    const std::size_t full = mask_pixel_counts(alone.mask, 1)[1];
    if (full == 0) continue;
    out[k] =
        std::min(1.0, static_cast<double>(seen[static_cast<std::size_t>(mask_ids[k])]) / static_cast<double>(full));
  }
  return out;
}

/// Mean of the finite values and the share of them below `below` (e.g. 0.25); {NaN, NaN} if none.
struct OcclusionSummary {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double share_below = std::numeric_limits<double>::quiet_NaN();
  std::size_t objects = 0;
};

inline OcclusionSummary summarize_visibility(const std::vector<double>& fractions, double below = 0.25) {
  OcclusionSummary s;
  double sum = 0.0;
  std::size_t low = 0;
  for (const double f : fractions) {
    if (!std::isfinite(f)) continue;
    sum += f;
    low += f < below;
    ++s.objects;
  }
  if (s.objects > 0) {
    s.mean = sum / static_cast<double>(s.objects);
    s.share_below = static_cast<double>(low) / static_cast<double>(s.objects);
  }
  return s;
}

}  // namespace clutterest
