#pragma once
// Exact unsigned distance from points to a triangle mesh: the closest point on a triangle
// (Voronoi-region test), brute force over all faces, and a uniform-grid accelerated query that
// answers exactly for distances below a chosen radius (what surface labels need).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "clutterest/geometry/mesh.hpp"

namespace clutterest {

/// Closest point to p on the triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
inline Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0f && d2 <= 0.0f) return a;
  const Vec3 bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0f && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0f && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0.0f && (d4 - d3) >= 0.0f && (d5 - d6) >= 0.0f) {
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const float denom = va + vb + vc;
  if (!(std::abs(denom) > 0.0f)) {  // degenerate triangle: nearest of its vertices
    const float da = ap.squaredNorm(), db = bp.squaredNorm(), dc = cp.squaredNorm();
    return da <= db && da <= dc ? a : (db <= dc ? b : c);
  }
  const float v = vb / denom, w = vc / denom;
  return a + ab * v + ac * w;
}

/// Distance from p to the mesh, checking every face (the reference answer).
inline float point_mesh_distance_brute_force(const TriangleMesh& mesh, const Vec3& p) {
  float best = std::numeric_limits<float>::infinity();
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const Vec3 q = closest_point_on_triangle(p, mesh.vertices.col(mesh.faces(0, f)),
                                             mesh.vertices.col(mesh.faces(1, f)), mesh.vertices.col(mesh.faces(2, f)));
    best = std::min(best, (p - q).squaredNorm());
  }
  return std::sqrt(best);
}

/// Uniform grid over the faces of a mesh. `distance(p)` is exact whenever the true distance is
/// below `radius` (the radius the grid was built for); otherwise it returns a value >= radius
/// (possibly +infinity). Build once per mesh, query many points (thread-safe, const).
class MeshDistanceGrid {
 public:
  MeshDistanceGrid(const TriangleMesh& mesh, float radius) : mesh_(mesh), radius_(radius) {
    check_mesh(mesh, "MeshDistanceGrid: mesh");
    CLUTTEREST_CHECK(radius > 0.0f && std::isfinite(radius),
                     "MeshDistanceGrid: radius must be positive and finite, got " + std::to_string(radius));
    lo_ = mesh.vertices.rowwise().minCoeff().array() - radius;
    const Vec3 hi = mesh.vertices.rowwise().maxCoeff().array() + radius;
    const Vec3 ext = hi - lo_;
    // Cells of at least 2 * radius, at most ~32^3 cells.
    cell_ = std::max(2.0f * radius, ext.maxCoeff() / 32.0f);
    for (int k = 0; k < 3; ++k) dims_[k] = std::max(1, static_cast<int>(std::ceil(ext[k] / cell_)));
    const std::size_t cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
    // Two passes (count, then fill) into one flat array: no per-cell allocations.
    start_.assign(cells + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<std::size_t> fill;
      if (pass == 1) {
        for (std::size_t i = 0; i < cells; ++i) start_[i + 1] += start_[i];
        faces_.resize(start_[cells]);
        fill.assign(start_.begin(), start_.end() - 1);
      }
      for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        Vec3 tlo = mesh.vertices.col(mesh.faces(0, f)), thi = tlo;
        for (int j = 1; j < 3; ++j) {
          tlo = tlo.cwiseMin(mesh.vertices.col(mesh.faces(j, f)));
          thi = thi.cwiseMax(mesh.vertices.col(mesh.faces(j, f)));
        }
        int a[3], b[3];
        for (int k = 0; k < 3; ++k) {
          a[k] = cell_index(tlo[k] - radius, k);
          b[k] = cell_index(thi[k] + radius, k);
        }
        for (int z = a[2]; z <= b[2]; ++z)
          for (int y = a[1]; y <= b[1]; ++y)
            for (int x = a[0]; x <= b[0]; ++x) {
              const std::size_t c = flat(x, y, z);
              if (pass == 0) {
                ++start_[c + 1];
              } else {
                faces_[fill[c]++] = static_cast<int>(f);
              }
            }
      }
    }
  }

  float radius() const { return radius_; }

  /// Exact distance when it is below radius(); otherwise a value >= radius().
  float distance(const Vec3& p) const {
    const Vec3 r = (p - lo_) / cell_;
    if ((r.array() < 0.0f).any() || r.x() >= dims_[0] || r.y() >= dims_[1] || r.z() >= dims_[2]) {
      return std::numeric_limits<float>::infinity();  // farther than radius from every face
    }
    const std::size_t c = flat(static_cast<int>(r.x()), static_cast<int>(r.y()), static_cast<int>(r.z()));
    float best = std::numeric_limits<float>::infinity();
    for (std::size_t i = start_[c]; i < start_[c + 1]; ++i) {
      const int f = faces_[i];
      const Vec3 q =
          closest_point_on_triangle(p, mesh_.vertices.col(mesh_.faces(0, f)), mesh_.vertices.col(mesh_.faces(1, f)),
                                    mesh_.vertices.col(mesh_.faces(2, f)));
      best = std::min(best, (p - q).squaredNorm());
    }
    return std::sqrt(best);
  }

 private:
  int cell_index(float x, int k) const {
    const int i = static_cast<int>(std::floor((x - lo_[k]) / cell_));
    return std::clamp(i, 0, dims_[k] - 1);
  }
  std::size_t flat(int x, int y, int z) const { return (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x; }

  TriangleMesh mesh_;
  float radius_;
  Vec3 lo_;
  float cell_ = 1.0f;
  int dims_[3] = {1, 1, 1};
  std::vector<std::size_t> start_;
  std::vector<int> faces_;
};

}  // namespace clutterest
