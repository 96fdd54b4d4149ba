#pragma once
// Depth completion inside instance masks, for the pixels a real sensor loses (docs/sensor.md:
// stereo shadows, depth edges, steep walls). A lost pixel of an object (inside its mask, or with
// `band` > 0 within `band` px of exactly one object's segment) gets the depth of the surface the
// camera saw around it: inverse depth 1/z is fitted as a plane a + b u + c v to the object's own
// returns in a (2 radius + 1)^2 window (1/z is exactly linear in the pixel coordinates on any plane
// seen by a pinhole camera), and the fit's value at the pixel is its depth. Never across
// instances: the support is one object's pixels only, and a pixel outside the masks next to two
// objects is left lost. Never into free space: a fill nearer than every return around it (the
// free-space rule's 3 x 3 window, sensing/free_space.hpp) is refused, since there the camera saw
// past it. A fill must also fit its support (RMS residual) and stay within the support's depth
// range (no extrapolation past the surface seen). Later passes may lean on earlier fills, so holes
// wider than the window close from their rims inwards; every pass reads the previous one only, so
// the result does not depend on the order of the pixels.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "clutterest/core/error.hpp"
#include "clutterest/core/image.hpp"

namespace clutterest {

struct DepthCompletionStats {
  int lost = 0;             ///< candidates: lost pixels inside a mask or within the band of one segment
  int filled = 0;           ///< of which filled (inside masks + claimed)
  int claimed = 0;          ///< filled pixels outside every mask (band), now in the segment's mask
  int refused_free = 0;     ///< fits in front of observed free space
  int refused_fit = 0;      ///< fits with too large a residual, or outside the support's depth range
  int between_objects = 0;  ///< lost pixels outside the masks within the band of two or more segments
};

struct SegmentDepthCompletion {
  int radius = 3;               ///< px: the support window is (2 radius + 1)^2
  int band = 0;                 ///< px outside a segment a lost pixel may be claimed (0: inside masks only)
  int min_support = 6;          ///< the object's returns needed in the window
  float max_step = 0.01f;       ///< m: support this far from the nearest support pixel's depth is left out
  float max_residual = 0.006f;  ///< m: RMS residual of the plane fit over its support (twice a D435's noise at 1 m)
  float margin = 0.004f;        ///< m: the free-space margin (FreeSpaceSettings::margin)
  int passes = 3;               ///< a pass may use the fills of the passes before it
  int extend = 1;               ///< px: how far past the object's own returns an edge fill may reach
  float min_depth = 0.0f;       ///< m: depths at or below are lost (no return)

  void validate() const {
    CLUTTEREST_CHECK(radius >= 1 && radius <= 16,
                     "SegmentDepthCompletion: radius must be in [1, 16] px, got " + std::to_string(radius));
    CLUTTEREST_CHECK(band >= 0 && band <= radius,
                     "SegmentDepthCompletion: band must be in [0, radius], got " + std::to_string(band));
    CLUTTEREST_CHECK(min_support >= 3, "SegmentDepthCompletion: min_support must be >= 3 (a plane has 3 unknowns)");
    CLUTTEREST_CHECK(max_step > 0 && std::isfinite(max_step), "SegmentDepthCompletion: max_step must be positive");
    CLUTTEREST_CHECK(max_residual > 0 && std::isfinite(max_residual),
                     "SegmentDepthCompletion: max_residual must be positive");
    CLUTTEREST_CHECK(margin >= 0 && std::isfinite(margin), "SegmentDepthCompletion: margin must be >= 0");
    CLUTTEREST_CHECK(passes >= 1 && passes <= 16, "SegmentDepthCompletion: passes must be in [1, 16]");
    CLUTTEREST_CHECK(extend >= 0 && extend <= radius, "SegmentDepthCompletion: extend must be in [0, radius]");
    CLUTTEREST_CHECK(min_depth >= 0 && std::isfinite(min_depth), "SegmentDepthCompletion: min_depth must be >= 0");
  }

  /// Completes `depth` in place; `mask` gains the claimed band pixels. `stats` (optional)
  /// counts what happened over all passes.
  void operator()(DepthImage& depth, InstanceMask& mask, DepthCompletionStats* stats = nullptr) const {
    validate();
    CLUTTEREST_CHECK(mask.width == depth.width && mask.height == depth.height &&
                         depth.data.size() == static_cast<std::size_t>(depth.width) * depth.height &&
                         mask.data.size() == depth.data.size(),
                     "SegmentDepthCompletion: mask is " + std::to_string(mask.width) + " x " +
                         std::to_string(mask.height) + ", depth " + std::to_string(depth.width) + " x " +
                         std::to_string(depth.height));
    DepthCompletionStats st;
    const DepthImage observed = depth;  // the free-space test reads what the camera saw
    auto valid = [&](float d) { return std::isfinite(d) && d > min_depth; };
    std::vector<char> candidate(depth.data.size(), 0);
    std::vector<double> angles;  // fit()'s scratch
    for (int v = 0; v < depth.height; ++v)
      for (int u = 0; u < depth.width; ++u) {
        if (valid(depth(u, v))) continue;
        const bool inside = mask(u, v) != 0;
        const int near = inside || band == 0 ? 0 : segments_near(depth, mask, u, v, valid).second;
        if (near > 1) ++st.between_objects;  // left lost: never across instances
        if (inside || near == 1) {
          candidate[index(depth, u, v)] = 1;
          ++st.lost;
        }
      }
    for (int pass = 0; pass < passes; ++pass) {
      const DepthImage before = depth;
      const InstanceMask mask_before = mask;
      int filled_now = 0, refused_free = 0, refused_fit = 0;
      for (int v = 0; v < depth.height; ++v)
        for (int u = 0; u < depth.width; ++u) {
          const std::size_t i = index(depth, u, v);
          if (!candidate[i] || valid(before(u, v))) continue;
          std::uint16_t id = mask_before(u, v);
          const bool outside = id == 0;
          if (outside) {
            const auto [near_id, count] = segments_near(before, mask_before, u, v, valid);
            if (count != 1) continue;
            id = near_id;
          }
          float z = 0.0f;
          const Fit f = fit(before, observed, mask_before, u, v, id, valid, z, angles);
          if (f == Fit::none) continue;
          if (f == Fit::poor) {
            ++refused_fit;
            continue;
          }
          if (in_front_of_free_space(observed, u, v, z, valid)) {
            ++refused_free;
            continue;
          }
          depth(u, v) = z;
          if (outside) {
            mask(u, v) = id;
            ++st.claimed;
          }
          ++st.filled;
          ++filled_now;
        }
      st.refused_fit = refused_fit;  // those still lost after the last pass that ran
      st.refused_free = refused_free;
      if (filled_now == 0) break;
    }
    if (stats) *stats = st;
  }

 private:
  enum class Fit { none, poor, good };

  static std::size_t index(const DepthImage& d, int u, int v) {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(d.width) + static_cast<std::size_t>(u);
  }

  /// The segments with returns within `band` px of (u, v): one of them and how many (0, 1, or 2
  /// for two or more).
  template <class Valid>
  std::pair<std::uint16_t, int> segments_near(const DepthImage& depth, const InstanceMask& mask, int u, int v,
                                              Valid valid) const {
    std::uint16_t found = 0;
    for (int y = std::max(0, v - band); y <= std::min(depth.height - 1, v + band); ++y)
      for (int x = std::max(0, u - band); x <= std::min(depth.width - 1, u + band); ++x) {
        const std::uint16_t id = mask(x, y);
        if (id == 0 || !valid(depth(x, y))) continue;
        if (found != 0 && found != id) return {found, 2};
        found = id;
      }
    return {found, found != 0 ? 1 : 0};
  }

  /// Fits 1/z = a + b du + c dv to segment `id`'s returns around (u, v); `z` = 1/a.
  template <class Valid>
  Fit fit(const DepthImage& depth, const DepthImage& observed, const InstanceMask& mask, int u, int v, std::uint16_t id,
          Valid valid, float& z, std::vector<double>& angle) const {
    // The nearest support pixel's depth gates the rest (a depth edge inside the object).
    float nearest = 0.0f;
    int best = std::numeric_limits<int>::max();
    for (int y = std::max(0, v - radius); y <= std::min(depth.height - 1, v + radius); ++y)
      for (int x = std::max(0, u - radius); x <= std::min(depth.width - 1, u + radius); ++x) {
        if (mask(x, y) != id || !valid(depth(x, y))) continue;
        const int r2 = (x - u) * (x - u) + (y - v) * (y - v);
        if (r2 < best) best = r2, nearest = depth(x, y);
      }
    if (nearest == 0.0f) return Fit::none;
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    int n = 0;
    angle.clear();
    float lo = std::numeric_limits<float>::infinity(), hi = 0.0f;
    for (int y = std::max(0, v - radius); y <= std::min(depth.height - 1, v + radius); ++y)
      for (int x = std::max(0, u - radius); x <= std::min(depth.width - 1, u + radius); ++x) {
        const float d = depth(x, y);
        if (mask(x, y) != id || !valid(d) || std::abs(d - nearest) > max_step) continue;
        const Eigen::Vector3d a(1.0, x - u, y - v);
        ata += a * a.transpose();
        atb += a / static_cast<double>(d);
        lo = std::min(lo, d), hi = std::max(hi, d);
        angle.push_back(std::atan2(static_cast<double>(y - v), static_cast<double>(x - u)));
        ++n;
      }
    if (n < min_support) return Fit::none;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
    if (ldlt.info() != Eigen::Success || ldlt.rcond() < 1e-9) return Fit::none;  // collinear support
    const Eigen::Vector3d p = ldlt.solve(atb);
    if (!(p[0] > 0.0) || !std::isfinite(p[0])) return Fit::poor;
    z = static_cast<float>(1.0 / p[0]);
    // Inside the support (every half-plane through the pixel holds some of it), or at its edge
    // towards something nearer (an occluder the surface goes on under).
    std::sort(angle.begin(), angle.end());
    double gap = angle.front() + 2.0 * std::numbers::pi - angle.back();
    for (std::size_t i = 1; i < angle.size(); ++i) gap = std::max(gap, angle[i] - angle[i - 1]);
    bool occluder = false;
    double sq = 0.0;
    for (int y = std::max(0, v - radius); y <= std::min(depth.height - 1, v + radius); ++y)
      for (int x = std::max(0, u - radius); x <= std::min(depth.width - 1, u + radius); ++x) {
        const float d = depth(x, y);
        if (!valid(d)) continue;
        if (mask(x, y) != id || std::abs(d - nearest) > max_step) {
          // Something seen farther than the fill beside it: the object's silhouette (a wall
          // turning away, its outline over the table), where its surface does not go on.
          if (d > z + max_step) return Fit::poor;
          occluder = occluder || (mask(x, y) != id && d < z - max_step);  // another object, nearer
          continue;
        }
        const double w = p[0] + p[1] * (x - u) + p[2] * (y - v);
        const double r = w > 0.0 ? 1.0 / w - d : 1.0;
        sq += r * r;
      }
    if (gap >= std::numbers::pi) {
      // At the support's edge: only next to an occluder, and only `extend` px past what the
      // camera itself saw of this object (not past earlier fills).
      if (!occluder) return Fit::poor;
      bool near_seen = false;
      for (int y = std::max(0, v - extend); y <= std::min(depth.height - 1, v + extend) && !near_seen; ++y)
        for (int x = std::max(0, u - extend); x <= std::min(depth.width - 1, u + extend); ++x)
          if (mask(x, y) == id && valid(observed(x, y))) {
            near_seen = true;
            break;
          }
      if (!near_seen) return Fit::poor;
    }
    const float slack = margin;
    if (std::sqrt(sq / n) > max_residual || z < lo - slack || z > hi + slack) return Fit::poor;
    return Fit::good;
  }

  /// The free-space rule's window at a pixel without a return: free when the 3 x 3 window has
  /// returns and every one of them lies beyond `z` by more than the margin.
  template <class Valid>
  bool in_front_of_free_space(const DepthImage& observed, int u, int v, float z, Valid valid) const {
    int seen = 0;
    for (int y = std::max(0, v - 1); y <= std::min(observed.height - 1, v + 1); ++y)
      for (int x = std::max(0, u - 1); x <= std::min(observed.width - 1, u + 1); ++x) {
        const float d = observed(x, y);
        if (!valid(d)) continue;
        if (!(z < d - margin)) return false;
        ++seen;
      }
    return seen > 0;
  }
};

}  // namespace clutterest
