#pragma once
// Triangle meshes: vertices as a 3 x V cloud, faces as 3 x F vertex indices (counter-clockwise
// seen from outside, so face normals point outwards).

#include <Eigen/Core>

#include <string>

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
                     name + " has face indices outside [0, " +
                         std::to_string(mesh.num_vertices()) + ")");
  }
}

/// The mesh with every vertex moved by `pose`.
inline TriangleMesh transformed(const TriangleMesh& mesh, const Pose& pose) {
  TriangleMesh out;
  out.vertices = transform(pose, mesh.vertices);
  out.faces = mesh.faces;
  return out;
}

}  // namespace clutterest
