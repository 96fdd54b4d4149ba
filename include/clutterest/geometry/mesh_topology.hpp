#pragma once
// The topology check behind "watertight", with diagnostics (how many boundary, non-manifold,
// inconsistently oriented edges), and small mesh edits (flip, translate). Volumes, areas, bounds
// and merging live in geometry/mesh.hpp.

#include <algorithm>
#include <cstdint>
#include <string>
#include <unordered_map>

#include "clutterest/geometry/mesh.hpp"

namespace clutterest {

/// Edge statistics of a mesh. A mesh is watertight when every undirected edge is used exactly
/// once in each direction (so: closed, two faces per edge, consistently oriented) and no face
/// repeats a vertex index. Outward orientation is then signed_volume(mesh) > 0.
struct MeshTopology {
  std::int64_t edges = 0;               ///< distinct undirected edges
  std::int64_t boundary_edges = 0;      ///< used by one face only (holes)
  std::int64_t non_manifold_edges = 0;  ///< used by more than two faces
  std::int64_t inconsistent_edges = 0;  ///< used by two faces in the same direction (flipped faces)
  std::int64_t degenerate_faces = 0;    ///< faces that repeat a vertex index

  bool watertight() const {
    return edges > 0 && boundary_edges == 0 && non_manifold_edges == 0 && inconsistent_edges == 0 &&
           degenerate_faces == 0;
  }
};

/// Counts the edges of the mesh by how its faces use them.
inline MeshTopology mesh_topology(const TriangleMesh& mesh) {
  check_mesh(mesh, "mesh_topology: mesh");
  struct Uses {
    int forward = 0;   // as lo -> hi
    int backward = 0;  // as hi -> lo
  };
  std::unordered_map<std::uint64_t, Uses> edges;
  edges.reserve(static_cast<std::size_t>(mesh.num_faces()) * 2);
  MeshTopology t;
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const int idx[3] = {mesh.faces(0, f), mesh.faces(1, f), mesh.faces(2, f)};
    if (idx[0] == idx[1] || idx[1] == idx[2] || idx[2] == idx[0]) {
      ++t.degenerate_faces;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const int a = idx[k], b = idx[(k + 1) % 3];
      const auto lo = static_cast<std::uint64_t>(std::min(a, b));
      const auto hi = static_cast<std::uint64_t>(std::max(a, b));
      Uses& u = edges[(lo << 32) | hi];
      (a < b ? u.forward : u.backward) += 1;
    }
  }
  t.edges = static_cast<std::int64_t>(edges.size());
  for (const auto& entry : edges) {
    const Uses& u = entry.second;
    const int total = u.forward + u.backward;
    if (total == 1) {
      ++t.boundary_edges;
    } else if (total > 2) {
      ++t.non_manifold_edges;
    } else if (u.forward != 1) {
      ++t.inconsistent_edges;
    }
  }
  return t;
}

/// True when the mesh is closed, every edge is shared by exactly two faces and the faces are
/// consistently oriented (see MeshTopology).
inline bool is_watertight(const TriangleMesh& mesh) { return mesh_topology(mesh).watertight(); }

/// The mesh with every face's orientation reversed (inside out).
inline TriangleMesh flipped(const TriangleMesh& mesh) {
  TriangleMesh out = mesh;
  out.faces.row(1).swap(out.faces.row(2));
  return out;
}

/// The mesh moved by `offset`.
inline TriangleMesh translated(const TriangleMesh& mesh, const Vec3& offset) {
  TriangleMesh out = mesh;
  out.vertices.colwise() += offset;
  return out;
}

}  // namespace clutterest
