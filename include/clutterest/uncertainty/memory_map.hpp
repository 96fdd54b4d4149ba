#pragma once
// The uncertainty map with memory (docs/memory.md, "The uncertainty rule"). Same grid, splat,
// per-pixel maximum and per-object summaries as MapBuilder::uncertainty (uncertainty/map.hpp);
// what changes is which footprint pixels count as seen, and by how much a pixel's uncertainty
// drops with the number of views that saw it.
//
// For a completed point i of object k, at map pixel p_i, with fused value f_i (Eq. (7)):
//   now_i   = the current instance map shows k at p_i (MapBuilder's "seen", judged per point);
//   v_i     = the number of views that observed k's surface at p_i: the largest view count of
//             k's remembered points (its accumulated cloud at its current pose, splatted like the
//             completed points) at p_i; 0 when none lands there;
//   seen_i  = now_i or v_i >= 1                                     (seen in any view)
//   u_i     = f_i * (1 - view_decay)^(min(max(v_i, 1), max_views) - 1)    if seen_i
//   u_i     = 1 - (1 - f_i) * (1 - unseen_raise)                    otherwise (MapBuilder's rule)
// then u_i is splatted and each pixel combines the values there by MapBuilder's PixelRule (the
// mean by default), as in MapBuilder. A footprint
// pixel is marked seen when the current view shows k there or a remembered point lands there.
// A region seen once keeps the estimator's value, each further distinct view multiplies it by
// (1 - view_decay), and a region seen in an earlier view is no longer raised as unseen even when
// it is hidden now. With no remembered points (memory off) the map equals MapBuilder's exactly.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/image.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/estimate/estimate.hpp"
#include "clutterest/uncertainty/map.hpp"

namespace clutterest {

/// What the memory knows about one object's surface: its accumulated points at the object's
/// current pose (world frame) and, per point, how many views saw it.
struct RememberedSurface {
  Cloud points = Cloud(3, 0);
  std::vector<std::uint16_t> views;

  void validate(const std::string& name) const {
    CLUTTEREST_CHECK(
        views.size() == static_cast<std::size_t>(points.cols()),
        name + ": " + std::to_string(points.cols()) + " points but " + std::to_string(views.size()) + " view counts");
  }
};

struct MemoryMapBuilder {
  struct Settings {
    MapBuilder::Settings map;  ///< grid, splat radius, unseen_raise (as MapBuilder)
    float view_decay = 0.25f;  ///< per further view, u *= 1 - view_decay
    int max_views = 4;         ///< views beyond this do not lower u further
  };
  Settings settings;

  /// As MapBuilder::heights.
  HeightMap heights(const Observation& obs, const std::vector<ObjectEstimate>& estimates, int threads = 1) const {
    return MapBuilder{settings.map}.heights(obs, estimates, threads);
  }

  /// The uncertainty map with the memory rule (file comment). `remembered` is empty (no memory)
  /// or has one entry per estimate (an entry may be empty: an object seen for the first time).
  /// Objects on up to `threads` threads (0 = all cores); the map does not depend on the count.
  UncertaintyMap uncertainty(const std::vector<ObjectEstimate>& estimates, const HeightMap& observed,
                             const std::vector<RememberedSurface>& remembered = {}, int threads = 1) const {
    const MapGrid& g = settings.map.grid;
    g.validate();
    CLUTTEREST_CHECK(
        settings.map.splat_radius >= 0 && settings.map.splat_radius < 50,
        "MemoryMapBuilder: splat_radius must be in [0, 50), got " + std::to_string(settings.map.splat_radius));
    CLUTTEREST_CHECK(settings.map.seen_tolerance >= 0 && settings.map.seen_tolerance < 50,
                     "MemoryMapBuilder: seen_tolerance must be in [0, 50)");
    CLUTTEREST_CHECK(
        settings.map.unseen_raise >= 0.0f && settings.map.unseen_raise <= 1.0f,
        "MemoryMapBuilder: unseen_raise must be in [0, 1], got " + std::to_string(settings.map.unseen_raise));
    CLUTTEREST_CHECK(settings.view_decay >= 0.0f && settings.view_decay < 1.0f,
                     "MemoryMapBuilder: view_decay must be in [0, 1), got " + std::to_string(settings.view_decay));
    CLUTTEREST_CHECK(settings.max_views >= 1, "MemoryMapBuilder: max_views must be >= 1");
    CLUTTEREST_CHECK(observed.height.width == g.width && observed.height.height == g.height &&
                         observed.instance.width == g.width && observed.instance.height == g.height,
                     "MemoryMapBuilder::uncertainty: the height map's size does not match the grid");
    CLUTTEREST_CHECK(estimates.size() < 65535, "MemoryMapBuilder: too many objects");
    CLUTTEREST_CHECK(remembered.empty() || remembered.size() == estimates.size(),
                     "MemoryMapBuilder::uncertainty: " + std::to_string(remembered.size()) +
                         " remembered surfaces for " + std::to_string(estimates.size()) + " estimates");
    const bool mean_rule = settings.map.pixel == PixelRule::mean;
    const int r = settings.map.splat_radius;
    const float keep = 1.0f - settings.map.unseen_raise;
    const float decay = 1.0f - settings.view_decay;
    return assemble_map(g, estimates.size(), threads, [&](std::size_t k, ObjectFootprint& fp) {
      const ObjectEstimate& e = estimates[k];
      check_estimate_sizes(e, "MemoryMapBuilder::uncertainty: object " + std::to_string(k));
      const ViewCounts views = remembered.empty() ? ViewCounts{} : view_counts(remembered[k], k);
      const std::uint16_t label = static_cast<std::uint16_t>(k + 1);
      FootprintSplat splat(g, r, mean_rule);
      const Eigen::Index ns = e.shape.points.cols();
      for (Eigen::Index i = 0; i < ns + e.hidden.cols(); ++i) {  // the shape, then its hidden extent
        const Vec3 p = i < ns ? Vec3(e.shape.points.col(i)) : Vec3(e.hidden.col(i - ns));
        const float f = i < ns ? e.fused[i] : e.hidden_fused[i - ns];
        int u0 = 0, v0 = 0;
        if (!p.allFinite() || !std::isfinite(f) || !g.pixel(p.x(), p.y(), u0, v0)) continue;
        // The rule is judged at the point's own pixel, then the value is splatted (MapBuilder).
        const float c = std::clamp(f, 0.0f, 1.0f);
        const int nv = views.at(u0, v0);
        float val = 0.0f;
        if (seen_near(observed.instance, u0, v0, label, settings.map.seen_tolerance) || nv >= 1) {
          const int n = std::min(std::max(nv, 1), settings.max_views);
          val = n == 1 ? c : c * std::pow(decay, static_cast<float>(n - 1));
        } else {
          val = 1.0f - (1.0f - c) * keep;  // MapBuilder's unseen-pixel rule
        }
        splat.add(u0, v0, val);
      }
      splat.finish(fp, [&](int idx) {
        return observed.instance.data[static_cast<std::size_t>(idx)] == label ||
               views.at(idx % g.width, idx / g.width) >= 1;
      });
    });
  }

 private:
  /// Per pixel, the largest view count of the remembered points splatted there, in a box around them.
  struct ViewCounts {
    SplatBox box;
    std::vector<std::uint16_t> n;  ///< per box cell
    int at(int u, int v) const { return box.contains(u, v) ? n[box.at(u, v)] : 0; }
  };
  ViewCounts view_counts(const RememberedSurface& rs, std::size_t k) const {
    rs.validate("MemoryMapBuilder::uncertainty: remembered surface " + std::to_string(k));
    const MapGrid& g = settings.map.grid;
    const int r = settings.map.splat_radius;
    struct At {
      int u, v;
      std::uint16_t n;
    };
    std::vector<At> pts;
    for (Eigen::Index i = 0; i < rs.points.cols(); ++i) {
      const std::uint16_t n = rs.views[static_cast<std::size_t>(i)];
      const Vec3 p = rs.points.col(i);
      int u0 = 0, v0 = 0;
      if (n == 0 || !p.allFinite() || !g.pixel(p.x(), p.y(), u0, v0)) continue;
      pts.push_back({u0, v0, n});
    }
    ViewCounts c;
    c.box = SplatBox::around(pts, r, g);
    c.n.assign(c.box.cells(), 0);
    for (const At& a : pts) c.box.square(a.u, a.v, r, [&](std::size_t at) { c.n[at] = std::max(c.n[at], a.n); });
    return c;
  }
};

}  // namespace clutterest
