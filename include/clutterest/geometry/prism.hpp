#pragma once
// The extruded prism under a top-down view: the classical completion of a partial view seen from
// above. top = the visible points; walls = vertical columns dropped to the table from the outline
// of the object's mask; bottom = the footprint at the table height. No interior points.
//
// Two constructions share the same idea:
//  - extruded_prism(depth, mask, camera): from the camera's dense instance mask (pixels), in
//    sensing/view_prism.hpp (it needs the camera model);
//  - extruded_prism(cloud): from the partial cloud alone, via a top-down orthographic height grid
//    (what the estimators use: they see the cloud only).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/image.hpp"
#include "clutterest/core/types.hpp"

namespace clutterest {

enum class PrismPart : std::uint8_t { top = 0, wall = 1, bottom = 2 };

struct PrismSurface {
  Cloud points;                  ///< 3 x M, same frame as the input (world, z up)
  std::vector<PrismPart> parts;  ///< one per point
  /// Per point, 0 at the visible rim/top, 1 at the table (walls), 1 for the bottom, 0 for the top:
  /// how far the point is, in height, from what the camera saw.
  Scalars depth_fraction;

  Eigen::Index size() const { return points.cols(); }
  /// The points of one part.
  Cloud part(PrismPart which) const {
    Eigen::Index n = 0;
    for (auto p : parts) n += (p == which);
    Cloud out(3, n);
    Eigen::Index k = 0;
    for (Eigen::Index i = 0; i < points.cols(); ++i)
      if (parts[static_cast<std::size_t>(i)] == which) out.col(k++) = points.col(i);
    return out;
  }
};

struct PrismSettings {
  float table_z = 0.0f;      ///< height of the table top (the bottom of the prism)
  float wall_step = 0.0f;    ///< vertical spacing of wall points, metres; 0 = the lateral spacing
  float min_height = 1e-3f;  ///< no wall below a rim closer than this to the table
  bool walls = true;
  bool bottom = true;
};

namespace detail {

struct PrismBuilder {
  std::vector<Vec3> pts;
  std::vector<PrismPart> parts;
  std::vector<float> depth_fraction;

  void add(const Vec3& p, PrismPart part, float f) {
    pts.push_back(p);
    parts.push_back(part);
    depth_fraction.push_back(f);
  }
  // Column from rim point r down to (but not including) the table; spacing `step`.
  void wall(const Vec3& r, float table_z, float step, float min_height) {
    const float h = r.z() - table_z;
    if (!(h > min_height) || !(step > 0.0f)) return;
    const int n = static_cast<int>(std::floor(h / step));
    for (int k = 1; k <= n; ++k) {
      const float z = r.z() - static_cast<float>(k) * step;
      if (z <= table_z + 0.25f * step) break;  // the bottom covers the table row
      add(Vec3(r.x(), r.y(), z), PrismPart::wall, (r.z() - z) / h);
    }
  }
  PrismSurface finish() {
    PrismSurface s;
    s.points.resize(3, static_cast<Eigen::Index>(pts.size()));
    for (std::size_t i = 0; i < pts.size(); ++i) s.points.col(static_cast<Eigen::Index>(i)) = pts[i];
    s.parts = std::move(parts);
    s.depth_fraction =
        Eigen::Map<const Scalars>(depth_fraction.data(), static_cast<Eigen::Index>(depth_fraction.size()));
    return s;
  }
};

inline bool on_outline(const Image<std::uint8_t>& m, int u, int v) {
  static constexpr int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
  for (int k = 0; k < 4; ++k) {
    const int a = u + du[k], b = v + dv[k];
    if (!m.contains(a, b) || !m(a, b)) return true;
  }
  return false;
}

}  // namespace detail

struct CloudPrismSettings {
  PrismSettings prism;
  float cell = 0.002f;  ///< top-down grid cell, metres (about one camera pixel at the table)
  int closing = 1;      ///< morphological closing radius in cells (fills sampling holes)
};

/// Prism from a partial cloud alone (world frame, z up): the cloud is binned on a top-down grid
/// of `cell`-sized squares; the occupied cells (after a closing that fills sampling holes) are
/// the footprint; the walls drop from the outline cells, starting at the lowest visible point of
/// the cell (where the visible surface ends); the top is the cloud itself.
CLUTTEREST_INLINE PrismSurface extruded_prism(const Cloud& visible, const CloudPrismSettings& settings = {})
#if CLUTTEREST_DEFINE
{
  check_cloud(visible, "extruded_prism: visible cloud");
  CLUTTEREST_CHECK(settings.cell > 0.0f && std::isfinite(settings.cell), "extruded_prism: cell size must be positive");
  CLUTTEREST_CHECK(settings.closing >= 0, "extruded_prism: closing radius must be >= 0");
  const float h = settings.cell;
  const float table = settings.prism.table_z;
  const int pad = settings.closing + 1;
  const Vec2 lo = visible.topRows<2>().rowwise().minCoeff();
  const Vec2 hi = visible.topRows<2>().rowwise().maxCoeff();
  const int w = static_cast<int>(std::floor((hi.x() - lo.x()) / h)) + 1 + 2 * pad;
  const int ht = static_cast<int>(std::floor((hi.y() - lo.y()) / h)) + 1 + 2 * pad;
  CLUTTEREST_CHECK(static_cast<double>(w) * ht < 4.0e7,
                   "extruded_prism: the cloud spans too many grid cells (is it in metres?)");
  auto cell_of = [&](const Vec3& p, int& u, int& v) {
    u = static_cast<int>(std::floor((p.x() - lo.x()) / h)) + pad;
    v = static_cast<int>(std::floor((p.y() - lo.y()) / h)) + pad;
  };
  // Per cell: the index of the lowest point (the rim of the visible surface at the outline).
  Image<int> lowest(w, ht, -1);
  Image<std::uint8_t> occ(w, ht, 0);
  for (Eigen::Index i = 0; i < visible.cols(); ++i) {
    int u, v;
    cell_of(visible.col(i), u, v);
    occ(u, v) = 1;
    int& l = lowest(u, v);
    if (l < 0 || visible(2, i) < visible(2, l)) l = static_cast<int>(i);
  }
  // Closing: dilate then erode with a square of radius `closing`.
  Image<std::uint8_t> mask = occ;
  const int r = settings.closing;
  if (r > 0) {
    auto morph = [&](const Image<std::uint8_t>& in, bool dilate) {
      Image<std::uint8_t> out(w, ht, 0);
      for (int v = 0; v < ht; ++v)
        for (int u = 0; u < w; ++u) {
          bool any = false, all = true;
          for (int dv = -r; dv <= r; ++dv)
            for (int du = -r; du <= r; ++du) {
              const bool x = in.contains(u + du, v + dv) && in(u + du, v + dv);
              any = any || x;
              all = all && x;
            }
          out(u, v) = dilate ? any : all;
        }
      return out;
    };
    mask = morph(morph(occ, true), false);
    for (std::size_t i = 0; i < mask.data.size(); ++i) mask.data[i] |= occ.data[i];
  }
  detail::PrismBuilder b;
  for (Eigen::Index i = 0; i < visible.cols(); ++i) {
    Vec3 p = visible.col(i);
    p.z() = std::max(p.z(), table);
    b.add(p, PrismPart::top, 0.0f);
  }
  const float step = settings.prism.wall_step > 0.0f ? settings.prism.wall_step : h;
  for (int v = 0; v < ht; ++v) {
    for (int u = 0; u < w; ++u) {
      if (!mask(u, v)) continue;
      const Vec3 centre(lo.x() + (static_cast<float>(u - pad) + 0.5f) * h,
                        lo.y() + (static_cast<float>(v - pad) + 0.5f) * h, table);
      if (settings.prism.bottom) b.add(centre, PrismPart::bottom, 1.0f);
      if (!settings.prism.walls || !detail::on_outline(mask, u, v)) continue;
      Vec3 rim;
      if (lowest(u, v) >= 0) {
        rim = visible.col(lowest(u, v));
      } else {  // a cell filled by the closing: the lowest rim among its occupied neighbours
        float z = std::numeric_limits<float>::infinity();
        for (int dv = -r; dv <= r; ++dv)
          for (int du = -r; du <= r; ++du)
            if (lowest.contains(u + du, v + dv) && lowest(u + du, v + dv) >= 0)
              z = std::min(z, visible(2, lowest(u + du, v + dv)));
        if (!std::isfinite(z)) continue;
        rim = Vec3(centre.x(), centre.y(), z);
      }
      rim.z() = std::max(rim.z(), table);
      b.wall(rim, table, step, settings.prism.min_height);
    }
  }
  return b.finish();
}
#else
    ;
#endif

}  // namespace clutterest
