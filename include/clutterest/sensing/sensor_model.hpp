#pragma once
// A realistic active-stereo depth sensor (docs/sensor.md): turns the rasteriser's exact depth
// into what a camera such as the RealSense D435 returns.
//
// Effects, in this order, all decided on the exact input:
//  1. occlusion shadows: pixels the second imager (at +baseline along the camera's x axis) does
//     not see are lost; they lie on the -u side of every nearer surface, a band as wide as the
//     disparity step (fx b / z_near - fx b / z_far, camera pixels);
//  2. edge margin: far-side pixels within `edge_margin_px` of a depth step larger than
//     `edge_threshold` are lost (the matching window straddles the edge);
//  3. steep surfaces: the normal estimated from the depth image makes more than
//     `max_incidence_deg` with the viewing ray -> lost;
//  4. axial noise and quantisation in the disparity domain, d = f b / z (f = focal_px):
//     d' = step * round((d + sigma_d N(0, 1)) / step), z' = f b / d'. To first order
//     sigma_z = z^2 sigma_d / (f b) (Intel's stereo RMS-error formula, see docs/sensor.md) and
//     the depth levels are f b / (k step), spaced z^2 step / (f b).
//
// Input handling: 0, negative, NaN and inf pixels count as no return and come out 0 (the exact
// model returns its input unchanged, bit for bit, whatever it holds). An all-zero image stays
// all zero.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/image.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/sensing/camera.hpp"

namespace clutterest {

struct SensorModel {
  double baseline = 0.050;        ///< m between the imagers; the second one at +x of the camera
  double focal_px = 424.0;        ///< the sensor's focal length, pixels (disparity = focal_px b / z)
  double disparity_sigma = 0.0;   ///< px: RMS sub-pixel matching error (0 = no noise)
  double disparity_step = 0.0;    ///< px: disparity quantum (0 = not quantised)
  bool occlusion_shadow = false;  ///< lose what the second imager cannot see
  int edge_margin_px = 0;         ///< far-side pixels this close to an edge are lost (0 = off)
  double edge_threshold = 0.02;   ///< m: a larger step between neighbours is a depth edge
  double max_incidence_deg = 90;  ///< surface-to-ray angle above this -> lost (90 = off)

  /// No effect at all: apply_sensor returns its input bit for bit.
  static SensorModel exact() { return SensorModel{}; }

  /// Intel RealSense D435-like (numbers and sources: docs/sensor.md): 50 mm baseline, 424 px
  /// (its 848 x 480 mode, 90 degree field), 0.08 px RMS sub-pixel error, 1/32 px disparity
  /// step, shadows, a 2 px edge margin at 2 cm steps, nothing beyond 75 degrees incidence.
  static SensorModel realsense_d435() {
    SensorModel m;
    m.baseline = 0.050;
    m.focal_px = 424.0;
    m.disparity_sigma = 0.08;
    m.disparity_step = 1.0 / 32.0;
    m.occlusion_shadow = true;
    m.edge_margin_px = 2;
    m.edge_threshold = 0.02;
    m.max_incidence_deg = 75.0;
    return m;
  }

  bool is_exact() const {
    return disparity_sigma == 0.0 && disparity_step == 0.0 && !occlusion_shadow && edge_margin_px == 0 &&
           max_incidence_deg >= 90.0;
  }

  /// Throws clutterest::Error on impossible settings.
  void validate() const {
    CLUTTEREST_CHECK(std::isfinite(baseline) && baseline > 0,
                     "SensorModel::baseline must be a positive number of metres, got " + std::to_string(baseline));
    CLUTTEREST_CHECK(std::isfinite(focal_px) && focal_px > 0,
                     "SensorModel::focal_px must be positive, got " + std::to_string(focal_px));
    CLUTTEREST_CHECK(std::isfinite(disparity_sigma) && disparity_sigma >= 0,
                     "SensorModel::disparity_sigma must be >= 0 pixels, got " + std::to_string(disparity_sigma));
    CLUTTEREST_CHECK(std::isfinite(disparity_step) && disparity_step >= 0 && disparity_step <= 1,
                     "SensorModel::disparity_step must be in [0, 1] pixel, got " + std::to_string(disparity_step));
    CLUTTEREST_CHECK(edge_margin_px >= 0 && edge_margin_px <= 16,
                     "SensorModel::edge_margin_px must be in [0, 16], got " + std::to_string(edge_margin_px));
    CLUTTEREST_CHECK(std::isfinite(edge_threshold) && edge_threshold > 0,
                     "SensorModel::edge_threshold must be positive, got " + std::to_string(edge_threshold));
    CLUTTEREST_CHECK(max_incidence_deg > 0 && max_incidence_deg <= 90,
                     "SensorModel::max_incidence_deg must be in (0, 90], got " + std::to_string(max_incidence_deg));
  }

  /// First-order axial noise at depth z (m): z^2 sigma_d / (f b).
  double depth_sigma(double z) const { return z * z * disparity_sigma / (focal_px * baseline); }
  /// Spacing of the depth levels near z (m): z^2 step / (f b).
  double depth_resolution(double z) const { return z * z * disparity_step / (focal_px * baseline); }
};

namespace detail {

inline bool has_return(float z) { return std::isfinite(z) && z > 0.0f; }

/// Pixels the second imager cannot see: scanning each row from the right, a pixel whose
/// position in the second image (u - fx b / z) is not left of every pixel to its right's is
/// hidden behind one of them.
inline void mark_shadows(const DepthImage& in, double fx_baseline, std::vector<char>& lost) {
  for (int v = 0; v < in.height; ++v) {
    double nearest = std::numeric_limits<double>::infinity();  // min of u_r over the pixels right of u
    for (int u = in.width - 1; u >= 0; --u) {
      const float z = in(u, v);
      if (!has_return(z)) continue;
      const double ur = u - fx_baseline / z;
      if (ur >= nearest) lost[static_cast<std::size_t>(v) * in.width + u] = 1;
      nearest = std::min(nearest, ur);
    }
  }
}

/// Far-side pixels within `r` (Chebyshev) of a pixel nearer by more than `threshold`: the
/// nearest return over the (2 r + 1)^2 window, as a row then a column minimum.
inline void mark_edges(const DepthImage& in, int r, double threshold, std::vector<char>& lost) {
  const float inf = std::numeric_limits<float>::infinity();
  const int w = in.width, h = in.height;
  std::vector<float> rows(in.data.size(), inf);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      float m = inf;
      for (int a = std::max(0, u - r); a <= std::min(w - 1, u + r); ++a) {
        if (has_return(in(a, v))) m = std::min(m, in(a, v));
      }
      rows[static_cast<std::size_t>(v) * w + u] = m;
    }
  }
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float z = in(u, v);
      if (!has_return(z)) continue;
      float m = inf;
      for (int b = std::max(0, v - r); b <= std::min(h - 1, v + r); ++b)
        m = std::min(m, rows[static_cast<std::size_t>(b) * w + u]);
      if (m < z - threshold) lost[static_cast<std::size_t>(v) * w + u] = 1;
    }
  }
}

/// Pixels whose surface is seen at more than the limit from its normal. The tangent along u
/// (and v) uses the neighbour with the smaller depth change; none within `threshold` -> no
/// estimate, the pixel is kept.
inline void mark_steep(const DepthImage& in, const Camera& cam, double max_incidence_deg, double threshold,
                       std::vector<char>& lost) {
  const double c = std::cos(max_incidence_deg * 3.14159265358979323846 / 180.0), c2 = c * c;
  const auto& k = cam.intrinsics;
  auto point = [&](int u, int v) -> Eigen::Vector3d {  // Camera::unproject, in double
    const double z = in(u, v);
    return Eigen::Vector3d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
  };
  // Tangent from pixel (u, v) towards its smoother neighbour along (du, dv); false if none.
  auto tangent = [&](int u, int v, int du, int dv, Eigen::Vector3d& t) {
    double best = threshold;
    int side = 0;
    for (int s : {1, -1}) {
      const int a = u + s * du, b = v + s * dv;
      if (!in.contains(a, b) || !has_return(in(a, b))) continue;
      const double dz = std::abs(static_cast<double>(in(a, b)) - in(u, v));
      if (dz > best) continue;
      best = dz;
      side = s;
    }
    if (side != 0) t = side * (point(u + side * du, v + side * dv) - point(u, v));
    return side != 0;
  };
  for (int v = 0; v < in.height; ++v) {
    for (int u = 0; u < in.width; ++u) {
      if (!has_return(in(u, v))) continue;
      Eigen::Vector3d tu = Eigen::Vector3d::Zero(), tv = Eigen::Vector3d::Zero();
      if (!tangent(u, v, 1, 0, tu) || !tangent(u, v, 0, 1, tv)) continue;
      const Eigen::Vector3d n = tu.cross(tv), ray = point(u, v);
      const double dot = n.dot(ray);  // cos(angle) < c, squared
      if (dot * dot < c2 * n.squaredNorm() * ray.squaredNorm()) lost[static_cast<std::size_t>(v) * in.width + u] = 1;
    }
  }
}

}  // namespace detail

/// What `model` returns for the exact depth `exact` seen by `camera`; the noise is drawn from
/// Rng(seed), one normal per returned pixel in row-major order (same seed, same image).
inline DepthImage apply_sensor(const DepthImage& exact, const Camera& camera, const SensorModel& model,
                               std::uint64_t seed) {
  model.validate();
  camera.validate();
  CLUTTEREST_CHECK(exact.width == camera.intrinsics.width && exact.height == camera.intrinsics.height &&
                       exact.data.size() == static_cast<std::size_t>(exact.width) * exact.height,
                   "apply_sensor: depth image " + std::to_string(exact.width) + " x " + std::to_string(exact.height) +
                       " does not match the camera's " + std::to_string(camera.intrinsics.width) + " x " +
                       std::to_string(camera.intrinsics.height));
  if (model.is_exact()) return exact;
  std::vector<char> lost(exact.data.size(), 0);
  if (model.occlusion_shadow) detail::mark_shadows(exact, camera.intrinsics.fx * model.baseline, lost);
  if (model.edge_margin_px > 0) detail::mark_edges(exact, model.edge_margin_px, model.edge_threshold, lost);
  if (model.max_incidence_deg < 90.0) {
    detail::mark_steep(exact, camera, model.max_incidence_deg, model.edge_threshold, lost);
  }
  const double fb = model.focal_px * model.baseline;
  Rng rng(seed);
  DepthImage out(exact.width, exact.height, 0.0f);
  for (std::size_t i = 0; i < exact.data.size(); ++i) {
    const float z = exact.data[i];
    if (!detail::has_return(z) || lost[i]) continue;
    double d = fb / z;  // disparity, sensor pixels
    if (model.disparity_sigma > 0) d += model.disparity_sigma * rng.normal();
    if (model.disparity_step > 0) d = model.disparity_step * std::round(d / model.disparity_step);
    if (d > 0) out.data[i] = static_cast<float>(fb / d);  // a zero disparity has no depth
  }
  return out;
}

}  // namespace clutterest
