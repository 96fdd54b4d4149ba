#pragma once
// What an object rests on, from one top-down depth image: the height of its support.
//
// A completion extruded from a top-down view drops its walls to the table; an object lying on
// another one then gets walls through the object below. The camera cannot see under the object,
// but it sees what surrounds it: the ring of pixels within `ring` pixels of its mask, outside it.
// Ring points at least `below` lower than the object's lowest observed point are what it may rest
// on (the table, or the top of an object under it); higher ones are neighbours that rise past it
// and say nothing about its bottom. The support is the height that at least `coverage` of those
// candidates reach (their (1 - coverage) quantile): a box on a larger box is surrounded by that
// box's top, a box beside a lower one mostly by the table. Fewer than `min_points` candidates, or
// a support at the table: the table.
//
//   support_height(obs, instance, settings)   -> SupportEstimate
//   rest_on_support(shape, z)                 lifts completed points below z onto it

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/sensing/observation.hpp"

namespace clutterest {

struct SupportSettings {
  bool enabled = true;    ///< the explorer lifts completions onto their support (InteractiveExplorer)
  int ring = 4;           ///< pixels around the mask that count as its surroundings
  float below = 0.005f;   ///< m: candidates lie at least this far below the object's lowest observed point
  float coverage = 0.5f;  ///< share of the candidates that must reach the support height
  int min_points = 20;    ///< fewer candidates: the table
  float table_z = 0.0f;   ///< m, the table top (world z)

  void validate() const {
    CLUTTEREST_CHECK(ring >= 1 && ring <= 64, "SupportSettings: ring must be in [1, 64] pixels");
    CLUTTEREST_CHECK(std::isfinite(below) && below >= 0.0f, "SupportSettings: below must be >= 0 and finite");
    CLUTTEREST_CHECK(coverage > 0.0f && coverage <= 1.0f, "SupportSettings: coverage must be in (0, 1]");
    CLUTTEREST_CHECK(min_points >= 1, "SupportSettings: min_points must be >= 1");
    CLUTTEREST_CHECK(std::isfinite(table_z), "SupportSettings: table_z must be finite");
  }
};

struct SupportEstimate {
  float z = 0.0f;          ///< m, world height of the support (table_z when nothing else holds it)
  bool on_object = false;  ///< the support is above the table
  int ring_points = 0;     ///< valid ring pixels
  int candidates = 0;      ///< of which low enough to hold the object
};

/// The support of mask id `instance` in `obs` (see the file comment).
CLUTTEREST_INLINE SupportEstimate support_height(const Observation& obs, int instance, const SupportSettings& s = {})
#if CLUTTEREST_DEFINE
{
  s.validate();
  obs.camera.validate();
  const int w = obs.depth.width, h = obs.depth.height;
  CLUTTEREST_CHECK(obs.mask.width == w && obs.mask.height == h, "support_height: mask and depth sizes differ");
  CLUTTEREST_CHECK(w == obs.camera.intrinsics.width && h == obs.camera.intrinsics.height,
                   "support_height: depth image size does not match the camera");
  CLUTTEREST_CHECK(instance >= 1 && instance <= 65535, "support_height: instance must be a mask id in [1, 65535]");
  auto valid = [&](int u, int v) {
    const float d = obs.depth(u, v);
    return d > 0.0f && std::isfinite(d);
  };
  auto height = [&](int u, int v) {
    return (obs.camera.camera_to_world *
            obs.camera.unproject(static_cast<float>(u), static_cast<float>(v), obs.depth(u, v)))
        .z();
  };
  const auto id = static_cast<std::uint16_t>(instance);
  // The object's lowest observed point and its bounding box in the image.
  float lowest = std::numeric_limits<float>::infinity();
  int u0 = w, u1 = -1, v0 = h, v1 = -1;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      if (obs.mask(u, v) != id || !valid(u, v)) continue;
      lowest = std::min(lowest, height(u, v));
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
  SupportEstimate out;
  out.z = s.table_z;
  if (u1 < 0) return out;  // not seen: nothing to say
  // The ring: pixels within `ring` (Chebyshev) of the mask, not the object's.
  const int r = s.ring;
  const int bu0 = std::max(0, u0 - r), bu1 = std::min(w - 1, u1 + r), bv0 = std::max(0, v0 - r),
            bv1 = std::min(h - 1, v1 + r);
  const int bw = bu1 - bu0 + 1, bh = bv1 - bv0 + 1;
  std::vector<std::uint8_t> near(static_cast<std::size_t>(bw) * static_cast<std::size_t>(bh), 0);
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      if (obs.mask(u, v) != id) continue;
      for (int b = std::max(bv0, v - r); b <= std::min(bv1, v + r); ++b)
        for (int a = std::max(bu0, u - r); a <= std::min(bu1, u + r); ++a)
          near[static_cast<std::size_t>(b - bv0) * static_cast<std::size_t>(bw) + static_cast<std::size_t>(a - bu0)] =
              1;
    }
  std::vector<float> low;
  for (int v = bv0; v <= bv1; ++v)
    for (int u = bu0; u <= bu1; ++u) {
      if (!near[static_cast<std::size_t>(v - bv0) * static_cast<std::size_t>(bw) + static_cast<std::size_t>(u - bu0)])
        continue;
      if (obs.mask(u, v) == id || !valid(u, v)) continue;
      ++out.ring_points;
      const float z = height(u, v);
      if (z <= lowest - s.below) low.push_back(z);
    }
  out.candidates = static_cast<int>(low.size());
  if (out.candidates < s.min_points) return out;
  // The height that `coverage` of the candidates reach: their (1 - coverage) quantile.
  const std::size_t k = static_cast<std::size_t>(std::floor((1.0f - s.coverage) * static_cast<float>(low.size() - 1)));
  std::nth_element(low.begin(), low.begin() + static_cast<std::ptrdiff_t>(k), low.end());
  const float z = low[k];
  // Within a centimetre of the table it is the table (depth noise, a thin mat).
  if (z > s.table_z + 0.01f) {
    out.z = z;
    out.on_object = true;
  }
  return out;
}
#else
    ;
#endif

/// Lifts the points of `points` below `z` onto it (the completion's bottom on its support).
/// Returns how many moved.
inline Eigen::Index rest_on_support(Cloud& points, float z) {
  CLUTTEREST_CHECK(std::isfinite(z), "rest_on_support: z must be finite");
  Eigen::Index moved = 0;
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    if (points(2, i) < z) points(2, i) = z, ++moved;
  return moved;
}

}  // namespace clutterest
