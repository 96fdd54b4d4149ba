#pragma once
// Triangle meshes: vertices as a 3 x V cloud, faces as 3 x F vertex indices (counter-clockwise
// seen from outside, so face normals point outwards).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/types.hpp"

namespace clutterest {

using Faces = Eigen::Matrix<int, 3, Eigen::Dynamic>;

struct TriangleMesh {
  Cloud vertices;  ///< 3 x V, metres
  Faces faces;     ///< 3 x F, indices into vertices

  Eigen::Index num_vertices() const { return vertices.cols(); }
  Eigen::Index num_faces() const { return faces.cols(); }
  bool empty() const { return faces.cols() == 0; }
};

/// Throws clutterest::Error unless the mesh has faces, finite vertices and in-range indices.
inline void check_mesh(const TriangleMesh& mesh, const std::string& name) {
  CLUTTEREST_CHECK(mesh.num_faces() > 0, name + " has no faces");
  CLUTTEREST_CHECK(mesh.vertices.allFinite(), name + " has NaN or infinite vertices");
  if (mesh.num_faces() > 0) {
    CLUTTEREST_CHECK(mesh.faces.minCoeff() >= 0 && mesh.faces.maxCoeff() < mesh.num_vertices(),
                     name + " has face indices outside [0, " + std::to_string(mesh.num_vertices()) + ")");
  }
}

/// The mesh with every vertex moved by `pose`.
inline TriangleMesh transformed(const TriangleMesh& mesh, const Pose& pose) {
  TriangleMesh out;
  out.vertices = transform(pose, mesh.vertices);
  out.faces = mesh.faces;
  return out;
}

/// The mesh with every vertex scaled per axis about the origin (anisotropic scale factors
/// alpha = (ax, ay, az) of docs/method.md step 2). Negative factors would flip the orientation and are
/// rejected.
inline TriangleMesh scaled(const TriangleMesh& mesh, const Vec3& factors) {
  CLUTTEREST_CHECK(factors.allFinite() && (factors.array() > 0.0f).all(),
                   "scaled: scale factors must be finite and > 0");
  TriangleMesh out;
  out.vertices = factors.asDiagonal() * mesh.vertices;
  out.faces = mesh.faces;
  return out;
}

namespace detail {
/// Twice the vector area of face f: (v1 - v0) x (v2 - v0), in double for accuracy.
inline Eigen::Vector3d face_cross(const TriangleMesh& mesh, Eigen::Index f) {
  const Eigen::Vector3d v0 = mesh.vertices.col(mesh.faces(0, f)).cast<double>();
  const Eigen::Vector3d v1 = mesh.vertices.col(mesh.faces(1, f)).cast<double>();
  const Eigen::Vector3d v2 = mesh.vertices.col(mesh.faces(2, f)).cast<double>();
  return (v1 - v0).cross(v2 - v0);
}
}  // namespace detail

/// Area of every face (m^2), one entry per face; degenerate faces have area 0.
inline Eigen::VectorXd face_areas(const TriangleMesh& mesh) {
  check_mesh(mesh, "face_areas: mesh");
  Eigen::VectorXd areas(mesh.num_faces());
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    areas[f] = 0.5 * detail::face_cross(mesh, f).norm();
  }
  return areas;
}

/// Total surface area (m^2): the sum of the face areas.
inline double surface_area(const TriangleMesh& mesh) {
  // A plain loop: GCC 12 flags Eigen's AVX-512 sum() of a VectorXd as maybe-uninitialized.
  const Eigen::VectorXd areas = face_areas(mesh);
  double total = 0.0;
  for (Eigen::Index f = 0; f < areas.size(); ++f) total += areas[f];
  return total;
}

/// Unit outward normal of every face (counter-clockwise winding), one column per face;
/// degenerate (zero-area) faces get the zero vector.
inline Cloud face_normals(const TriangleMesh& mesh) {
  check_mesh(mesh, "face_normals: mesh");
  Cloud normals(3, mesh.num_faces());
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d c = detail::face_cross(mesh, f);
    const double n = c.norm();
    normals.col(f) = n > 0.0 ? (c / n).cast<float>().eval() : Vec3::Zero().eval();
  }
  return normals;
}

/// Enclosed volume (m^3) by the divergence theorem: sum over faces of v0 . (v1 x v2) / 6.
/// Positive for a closed, outward-oriented mesh; meaningless for an open one.
inline double signed_volume(const TriangleMesh& mesh) {
  check_mesh(mesh, "signed_volume: mesh");
  double volume = 0.0;
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d v0 = mesh.vertices.col(mesh.faces(0, f)).cast<double>();
    const Eigen::Vector3d v1 = mesh.vertices.col(mesh.faces(1, f)).cast<double>();
    const Eigen::Vector3d v2 = mesh.vertices.col(mesh.faces(2, f)).cast<double>();
    volume += v0.dot(v1.cross(v2));
  }
  return volume / 6.0;
}

/// Axis-aligned bounds of a cloud (metres). Throws on an empty or non-finite cloud.
inline Eigen::AlignedBox3f bounds(const Cloud& cloud) {
  check_cloud(cloud, "bounds: cloud");
  return Eigen::AlignedBox3f(cloud.rowwise().minCoeff(), cloud.rowwise().maxCoeff());
}

/// Axis-aligned bounds of the vertices that faces use (metres).
inline Eigen::AlignedBox3f bounds(const TriangleMesh& mesh) {
  check_mesh(mesh, "bounds: mesh");
  Eigen::AlignedBox3f box;  // empty
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) box.extend(mesh.vertices.col(mesh.faces(k, f)));
  }
  return box;
}

/// True when the mesh is closed and consistently oriented: every directed edge (i -> j) occurs
/// in exactly one face and its reverse (j -> i) in exactly one other face. Vertex positions are
/// not compared, so duplicated vertices make a mesh count as open.
inline bool is_closed(const TriangleMesh& mesh) {
  check_mesh(mesh, "is_closed: mesh");
  std::vector<std::pair<std::int64_t, std::int64_t>> edges;
  edges.reserve(static_cast<std::size_t>(mesh.num_faces()) * 3);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) edges.emplace_back(mesh.faces(k, f), mesh.faces((k + 1) % 3, f));
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (edges[e].first == edges[e].second) return false;                 // degenerate
    if (e + 1 < edges.size() && edges[e] == edges[e + 1]) return false;  // used twice
    const auto reverse = std::make_pair(edges[e].second, edges[e].first);
    if (!std::binary_search(edges.begin(), edges.end(), reverse)) return false;  // open edge
  }
  return true;
}

/// All meshes in one (vertices concatenated, face indices offset). Empty input parts are
/// skipped; the result must have at least one face.
CLUTTEREST_INLINE TriangleMesh merged(const std::vector<TriangleMesh>& parts)
#if CLUTTEREST_DEFINE
{
  Eigen::Index nv = 0, nf = 0;
  for (std::size_t p = 0; p < parts.size(); ++p) {
    if (parts[p].empty()) continue;
    check_mesh(parts[p], "merged: part " + std::to_string(p));
    nv += parts[p].num_vertices();
    nf += parts[p].num_faces();
  }
  CLUTTEREST_CHECK(nf > 0, "merged: all " + std::to_string(parts.size()) + " parts are empty");
  CLUTTEREST_CHECK(nv <= std::numeric_limits<int>::max(), "merged: too many vertices for int face indices");
  TriangleMesh out;
  out.vertices.resize(3, nv);
  out.faces.resize(3, nf);
  Eigen::Index v = 0, f = 0;
  for (const TriangleMesh& part : parts) {
    if (part.empty()) continue;
    out.vertices.middleCols(v, part.num_vertices()) = part.vertices;
    out.faces.middleCols(f, part.num_faces()) = part.faces.array() + static_cast<int>(v);
    v += part.num_vertices();
    f += part.num_faces();
  }
  return out;
}
#else
    ;
#endif

/// Two meshes in one.
inline TriangleMesh merged(const TriangleMesh& a, const TriangleMesh& b) {
  return merged(std::vector<TriangleMesh>{a, b});
}

}  // namespace clutterest
