#pragma once
// Small analytic meshes shared by the geometry tests (not a test file itself).

#include <cmath>
#include <vector>

#include "clutterest/core/random.hpp"
#include "clutterest/geometry/mesh.hpp"

namespace clutterest::test {

/// Appends triangle (i, j, k), flipped if needed so that its normal points away from `inside`
/// (correct for convex shapes).
inline void add_outward(std::vector<int>& idx, const Cloud& v, const Vec3& inside, int i, int j, int k) {
  const Vec3 n = (v.col(j) - v.col(i)).cross(v.col(k) - v.col(i));
  if (n.dot(v.col(i) - inside) < 0) std::swap(j, k);
  idx.insert(idx.end(), {i, j, k});
}

inline Faces to_faces(const std::vector<int>& idx) {
  Faces f(3, static_cast<Eigen::Index>(idx.size() / 3));
  for (std::size_t i = 0; i < idx.size(); ++i) f(i % 3, i / 3) = idx[i];
  return f;
}

/// Closed, outward-oriented box [lo, hi] (8 vertices, 12 faces).
inline TriangleMesh box_mesh(const Vec3& lo, const Vec3& hi) {
  TriangleMesh m;
  m.vertices.resize(3, 8);
  for (int i = 0; i < 8; ++i) {
    m.vertices.col(i) = Vec3((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
  }
  const Vec3 c = 0.5f * (lo + hi);
  std::vector<int> idx;
  const int quads[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    add_outward(idx, m.vertices, c, q[0], q[1], q[2]);
    add_outward(idx, m.vertices, c, q[0], q[2], q[3]);
  }
  m.faces = to_faces(idx);
  return m;
}

/// Closed UV sphere of radius r about c (poles + `rings` - 1 latitude rings of `segments`).
inline TriangleMesh sphere_mesh(const Vec3& c, float r, int rings = 24, int segments = 48) {
  std::vector<Vec3> pts;
  pts.push_back(c + Vec3(0, 0, r));
  for (int i = 1; i < rings; ++i) {
    const double th = M_PI * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * M_PI * j / segments;
      pts.push_back(
          c + r * Vec3(float(std::sin(th) * std::cos(ph)), float(std::sin(th) * std::sin(ph)), float(std::cos(th))));
    }
  }
  pts.push_back(c - Vec3(0, 0, r));
  TriangleMesh m;
  m.vertices.resize(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) m.vertices.col(i) = pts[i];
  auto ring = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  const int south = static_cast<int>(pts.size()) - 1;
  std::vector<int> idx;
  for (int j = 0; j < segments; ++j) {
    add_outward(idx, m.vertices, c, 0, ring(1, j), ring(1, j + 1));
    add_outward(idx, m.vertices, c, south, ring(rings - 1, j), ring(rings - 1, j + 1));
    for (int i = 1; i + 1 < rings; ++i) {
      add_outward(idx, m.vertices, c, ring(i, j), ring(i + 1, j), ring(i + 1, j + 1));
      add_outward(idx, m.vertices, c, ring(i, j), ring(i + 1, j + 1), ring(i, j + 1));
    }
  }
  m.faces = to_faces(idx);
  return m;
}

/// `n` independent random triangles in the unit cube (an open "triangle soup" whose faces have
/// very different areas).
inline TriangleMesh triangle_soup(int n, std::uint64_t seed) {
  Rng rng(seed);
  TriangleMesh m;
  m.vertices.resize(3, 3 * n);
  m.faces.resize(3, n);
  for (int f = 0; f < n; ++f) {
    const float s = static_cast<float>(rng.uniform(0.05, 1.0));  // spread the areas
    const Vec3 o(float(rng.uniform()), float(rng.uniform()), float(rng.uniform()));
    for (int k = 0; k < 3; ++k) {
      m.vertices.col(3 * f + k) =
          o + s * Vec3(float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-0.5, 0.5)));
      m.faces(k, f) = 3 * f + k;
    }
  }
  return m;
}

}  // namespace clutterest::test
