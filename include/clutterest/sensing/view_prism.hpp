#pragma once
// The extruded prism of an object seen by a camera (geometry/prism.hpp): from the camera's dense
// instance mask and depth image rather than from the partial cloud alone.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/core/image.hpp"
#include "clutterest/geometry/prism.hpp"
#include "clutterest/sensing/camera.hpp"

namespace clutterest {

/// Prism from a camera view: `object_mask` (non-zero = the object's pixels) and the depth image
/// of the same camera. The top is the object's unprojected pixels, the walls drop from the
/// outline pixels of the mask, the bottom is the vertical projection of the top to the table.
CLUTTEREST_INLINE PrismSurface extruded_prism(const DepthImage& depth, const Image<std::uint8_t>& object_mask,
                                              const Camera& camera, const PrismSettings& settings = {})
#if CLUTTEREST_DEFINE
{
  camera.validate();
  CLUTTEREST_CHECK(depth.width == camera.intrinsics.width && depth.height == camera.intrinsics.height,
                   "extruded_prism: depth image size does not match the camera");
  CLUTTEREST_CHECK(object_mask.width == depth.width && object_mask.height == depth.height,
                   "extruded_prism: object mask size does not match the depth image");
  // Only pixels with a valid depth belong to the object.
  Image<std::uint8_t> m(depth.width, depth.height, 0);
  std::size_t count = 0;
  for (std::size_t i = 0; i < depth.data.size(); ++i) {
    const float d = depth.data[i];
    m.data[i] = (object_mask.data[i] != 0 && d > 0.0f && std::isfinite(d)) ? 1 : 0;
    count += m.data[i];
  }
  CLUTTEREST_CHECK(count > 0, "extruded_prism: the object mask has no pixel with a valid depth");
  detail::PrismBuilder b;
  const float fx = camera.intrinsics.fx;
  for (int v = 0; v < m.height; ++v) {
    for (int u = 0; u < m.width; ++u) {
      if (!m(u, v)) continue;
      const float d = depth(u, v);
      Vec3 p = camera.camera_to_world * camera.unproject(static_cast<float>(u), static_cast<float>(v), d);
      p.z() = std::max(p.z(), settings.table_z);
      b.add(p, PrismPart::top, 0.0f);
      if (settings.bottom) b.add(Vec3(p.x(), p.y(), settings.table_z), PrismPart::bottom, 1.0f);
      if (settings.walls && detail::on_outline(m, u, v)) {
        const float step = settings.wall_step > 0.0f ? settings.wall_step : d / fx;
        b.wall(p, settings.table_z, step, settings.min_height);
      }
    }
  }
  return b.finish();
}
#else
    ;
#endif

/// Same, with the mask given as an instance mask and the object's instance id.
inline PrismSurface extruded_prism(const DepthImage& depth, const InstanceMask& mask, std::uint16_t instance,
                                   const Camera& camera, const PrismSettings& settings = {}) {
  CLUTTEREST_CHECK(mask.width == depth.width && mask.height == depth.height,
                   "extruded_prism: instance mask size does not match the depth image");
  Image<std::uint8_t> m(mask.width, mask.height, 0);
  for (std::size_t i = 0; i < mask.data.size(); ++i) m.data[i] = mask.data[i] == instance ? 1 : 0;
  return extruded_prism(depth, m, camera, settings);
}

}  // namespace clutterest
