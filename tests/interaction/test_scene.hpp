#pragma once
// Hand-built maps for the strategy and feasibility tests.

#include <functional>
#include <vector>

#include "clutterest/interaction/strategy.hpp"
#include "clutterest/uncertainty/map.hpp"

namespace test_scene {
using namespace clutterest;

/// An object whose completed points sit at the centres of an nx x ny pixel rectangle starting at
/// pixel (u0, v0), with fused value f(i, j) at pixel (u0 + i, v0 + j), all at height `z`.
inline ObjectEstimate rect(int u0, int v0, int nx, int ny, const std::function<float(int, int)>& f, float z = 0.05f,
                           const MapGrid& g = MapGrid{}) {
  ObjectEstimate e;
  e.shape.points.resize(3, nx * ny);
  e.fused.resize(nx * ny);
  int k = 0;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i, ++k) {
      const Vec2 c = g.centre(u0 + i, v0 + j);
      e.shape.points.col(k) = Vec3(c.x(), c.y(), z);
      e.fused[k] = f(i, j);
    }
  }
  e.shape.uncertainty = e.fused;
  e.partial = e.shape.points;
  e.frame.centroid = e.shape.points.rowwise().mean();
  return e;
}
inline ObjectEstimate square(int u0, int v0, int n, const std::function<float(int, int)>& f, float z = 0.05f,
                             const MapGrid& g = MapGrid{}) {
  return rect(u0, v0, n, n, f, z, g);
}

/// A scene: estimates, the observed height map (every object seen at its square, at height z,
/// the rest table at 0) and the uncertainty map (no splat).
struct Scene {
  std::vector<ObjectEstimate> estimates;
  HeightMap heights;
  UncertaintyMap uncertainty;
  std::vector<int> counts;

  void build(const std::vector<std::uint16_t>& hidden = {}) {
    MapBuilder b;
    b.settings.splat_radius = 0;
    Cloud all(3, 0);
    std::vector<std::uint16_t> labels;
    for (std::size_t k = 0; k < estimates.size(); ++k) {
      const Cloud& p = estimates[k].shape.points;
      Cloud grown(3, all.cols() + p.cols());
      grown << all, p;
      all = grown;
      const bool h = std::find(hidden.begin(), hidden.end(), k + 1) != hidden.end();
      labels.insert(labels.end(), static_cast<std::size_t>(p.cols()),
                    h ? std::uint16_t{0} : static_cast<std::uint16_t>(k + 1));
    }
    heights = b.heights(all, labels);
    for (auto& h : heights.height.data) {
      if (std::isnan(h)) h = 0.0f;  // the table everywhere else
    }
    uncertainty = b.uncertainty(estimates, heights);
    counts.assign(estimates.size(), 0);
  }
  PushContext context(int pushes_done = 0, PushBudget budget = {}, std::uint64_t seed = 0) const {
    return PushContext{estimates, heights, uncertainty, counts, pushes_done, budget, seed};
  }
};
}  // namespace test_scene
