#pragma once
// 3D convex hull of a point set (Quickhull, double precision): a watertight,
// outward-oriented triangle mesh of the hull's vertices. Used for the convex parts of objects
// (physics) and for the concavity checks of the catalogue.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/geometry/mesh.hpp"

namespace clutterest {

struct ConvexHullSettings {
  /// Points closer than this (times the point set's extent) to a face's plane count as on it.
  double relative_epsilon = 1e-9;
};

namespace detail {

struct HullFace {
  std::array<int, 3> v{};
  Eigen::Vector3d normal;  // outward, unit
  double offset = 0.0;     // normal . x = offset on the plane
  bool alive = true;
};

inline std::uint64_t hull_edge_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

}  // namespace detail

/// Convex hull of `points` (3 x N). Throws clutterest::Error when the points are fewer than four,
/// not finite, or (numerically) coplanar.
CLUTTEREST_INLINE TriangleMesh convex_hull(const Cloud& points, const ConvexHullSettings& settings = {})
#if CLUTTEREST_DEFINE
{
  check_cloud(points, "convex_hull: points", 4);
  CLUTTEREST_CHECK(settings.relative_epsilon >= 0.0 && std::isfinite(settings.relative_epsilon),
                   "convex_hull: relative_epsilon must be finite and >= 0");
  const Eigen::Index n = points.cols();
  std::vector<Eigen::Vector3d> p(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) p[static_cast<std::size_t>(i)] = points.col(i).cast<double>();

  const Eigen::Vector3d lo = points.rowwise().minCoeff().cast<double>();
  const Eigen::Vector3d hi = points.rowwise().maxCoeff().cast<double>();
  const double extent = (hi - lo).maxCoeff();
  const double eps = settings.relative_epsilon * std::max(extent, 1e-30);
  CLUTTEREST_CHECK(extent > 0.0, "convex_hull: all points coincide");

  // Initial tetrahedron: the two farthest axis extremes, the point farthest from their line,
  // the point farthest from their plane.
  std::array<int, 6> extremes{};
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Index imin = 0, imax = 0;
    points.row(axis).minCoeff(&imin);
    points.row(axis).maxCoeff(&imax);
    extremes[2 * axis] = static_cast<int>(imin);
    extremes[2 * axis + 1] = static_cast<int>(imax);
  }
  int i0 = extremes[0], i1 = extremes[1];
  double best = -1.0;
  for (int a = 0; a < 6; ++a) {
    for (int b = a + 1; b < 6; ++b) {
      const double d = (p[extremes[a]] - p[extremes[b]]).squaredNorm();
      if (d > best) {
        best = d;
        i0 = extremes[a];
        i1 = extremes[b];
      }
    }
  }
  const Eigen::Vector3d axis01 = (p[i1] - p[i0]).normalized();
  int i2 = -1;
  best = eps;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = p[i] - p[i0];
    const double dist = (d - d.dot(axis01) * axis01).norm();
    if (dist > best) {
      best = dist;
      i2 = i;
    }
  }
  CLUTTEREST_CHECK(i2 >= 0, "convex_hull: points are collinear");
  const Eigen::Vector3d n012 = (p[i1] - p[i0]).cross(p[i2] - p[i0]).normalized();
  int i3 = -1;
  best = eps;
  for (int i = 0; i < n; ++i) {
    const double dist = std::abs(n012.dot(p[i] - p[i0]));
    if (dist > best) {
      best = dist;
      i3 = i;
    }
  }
  CLUTTEREST_CHECK(i3 >= 0, "convex_hull: points are coplanar");

  // Quickhull (Barber et al. 1996): every face keeps the points outside it; the farthest such
  // point is added next, replacing the faces it sees (a connected region found by flooding) by a
  // fan from the region's horizon to the point.
  std::vector<detail::HullFace> faces;
  std::vector<std::vector<int>> outside;             // per face
  std::unordered_map<std::uint64_t, int> edge_face;  // directed edge -> face holding it
  auto distance = [&](int f, int i) { return faces[f].normal.dot(p[i]) - faces[f].offset; };
  auto add_face = [&](int a, int b, int c) {
    detail::HullFace f;
    f.v = {a, b, c};
    f.normal = (p[b] - p[a]).cross(p[c] - p[a]);
    const double len = f.normal.norm();
    f.normal = len > 0.0 ? Eigen::Vector3d(f.normal / len) : Eigen::Vector3d::Zero();
    f.offset = f.normal.dot(p[a]);
    const int id = static_cast<int>(faces.size());
    faces.push_back(f);
    outside.emplace_back();
    edge_face[detail::hull_edge_key(a, b)] = id;
    edge_face[detail::hull_edge_key(b, c)] = id;
    edge_face[detail::hull_edge_key(c, a)] = id;
    return id;
  };
  // Orient the tetrahedron so that i3 lies behind the base face.
  if (n012.dot(p[i3] - p[i0]) > 0) std::swap(i1, i2);
  std::vector<int> first_faces{add_face(i0, i1, i2), add_face(i0, i3, i1), add_face(i1, i3, i2), add_face(i2, i3, i0)};
  auto assign = [&](int i, const std::vector<int>& candidates) {
    int best_face = -1;
    double best_dist = eps;
    for (int f : candidates) {
      const double d = distance(f, i);
      if (d > best_dist) {
        best_dist = d;
        best_face = f;
      }
    }
    if (best_face >= 0) outside[static_cast<std::size_t>(best_face)].push_back(i);
  };
  for (int i = 0; i < n; ++i) {
    if (i != i0 && i != i1 && i != i2 && i != i3) assign(i, first_faces);
  }

  std::vector<int> stamp;  // visited marks per face, one stamp per added point
  std::vector<char> visible;
  std::vector<int> region, queue, orphans, new_faces;
  std::vector<std::array<int, 2>> horizon;
  std::unordered_map<int, int> horizon_starts;
  int round = 0;
  for (std::size_t next = 0; next < faces.size(); ++next) {
    while (faces[next].alive && !outside[next].empty()) {
      ++round;
      // The farthest outside point of this face.
      auto& out = outside[next];
      std::size_t far = 0;
      for (std::size_t k = 1; k < out.size(); ++k) {
        if (distance(static_cast<int>(next), out[k]) > distance(static_cast<int>(next), out[far])) far = k;
      }
      const int apex = out[far];
      // Flood the faces that see the apex.
      stamp.resize(faces.size(), 0);
      visible.resize(faces.size(), 0);
      region.assign(1, static_cast<int>(next));
      queue.assign(1, static_cast<int>(next));
      stamp[next] = round;
      visible[next] = 1;
      horizon.clear();
      while (!queue.empty()) {
        const int f = queue.back();
        queue.pop_back();
        for (int k = 0; k < 3; ++k) {
          const int a = faces[f].v[k], b = faces[f].v[(k + 1) % 3];
          const int g = edge_face.at(detail::hull_edge_key(b, a));
          if (stamp[g] != round) {
            stamp[g] = round;
            visible[g] = distance(g, apex) > eps ? 1 : 0;
            if (visible[g]) {
              region.push_back(g);
              queue.push_back(g);
            }
          }
          if (!visible[g]) horizon.push_back({a, b});
        }
      }
      // The horizon must be one simple loop; numerically ambiguous apexes that would pinch it
      // are dropped (they lie within rounding of the hull).
      horizon_starts.clear();
      bool simple = true;
      for (const auto& e : horizon) simple = simple && horizon_starts.emplace(e[0], e[1]).second;
      if (!simple) {
        out.erase(out.begin() + static_cast<std::ptrdiff_t>(far));
        for (int f : region) visible[f] = 0;
        continue;
      }
      orphans.clear();
      for (int f : region) {
        faces[f].alive = false;
        visible[f] = 0;
        for (int k = 0; k < 3; ++k) {
          edge_face.erase(detail::hull_edge_key(faces[f].v[k], faces[f].v[(k + 1) % 3]));
        }
        for (int i : outside[static_cast<std::size_t>(f)]) {
          if (i != apex) orphans.push_back(i);
        }
        outside[static_cast<std::size_t>(f)].clear();
        outside[static_cast<std::size_t>(f)].shrink_to_fit();
      }
      new_faces.clear();
      for (const auto& e : horizon) new_faces.push_back(add_face(e[0], e[1], apex));
      for (int i : orphans) assign(i, new_faces);
    }
  }

  std::vector<int> remap(static_cast<std::size_t>(n), -1);
  std::vector<int> used;
  Eigen::Index nf = 0;
  for (const auto& f : faces) {
    if (!f.alive) continue;
    ++nf;
    for (int v : f.v) {
      if (remap[static_cast<std::size_t>(v)] < 0) {
        remap[static_cast<std::size_t>(v)] = static_cast<int>(used.size());
        used.push_back(v);
      }
    }
  }
  TriangleMesh hull;
  hull.vertices.resize(3, static_cast<Eigen::Index>(used.size()));
  for (std::size_t k = 0; k < used.size(); ++k) {
    hull.vertices.col(static_cast<Eigen::Index>(k)) = points.col(used[k]);
  }
  hull.faces.resize(3, nf);
  Eigen::Index j = 0;
  for (const auto& f : faces) {
    if (!f.alive) continue;
    for (int k = 0; k < 3; ++k) hull.faces(k, j) = remap[static_cast<std::size_t>(f.v[k])];
    ++j;
  }
  return hull;
}
#else
    ;
#endif

/// Convex hull of a mesh's vertices.
inline TriangleMesh convex_hull(const TriangleMesh& mesh, const ConvexHullSettings& settings = {}) {
  check_mesh(mesh, "convex_hull: mesh");
  return convex_hull(mesh.vertices, settings);
}

}  // namespace clutterest
