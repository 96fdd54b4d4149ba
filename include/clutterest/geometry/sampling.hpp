#pragma once
// Uniform random points on a triangle mesh's surface (area-weighted face choice, uniform
// barycentric point in the face). Used for ground-truth object clouds and training labels.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/geometry/mesh.hpp"

namespace clutterest {

/// Surface samples with where they came from.
struct SurfaceSamples {
  Cloud points;                     ///< 3 x n, metres
  Cloud normals;                    ///< 3 x n, unit outward face normal of each sample's face
  std::vector<Eigen::Index> faces;  ///< face index of each sample
};

/// `n` points distributed uniformly over the surface of `mesh` (probability of a face = its area
/// / total area; within a face uniform, via the square-root barycentric map), with their faces
/// and normals. Deterministic for a seed; sample_surface(mesh, n, seed) returns the same points.
/// Throws if the mesh is invalid or has zero total area, or n < 0.
CLUTTEREST_INLINE SurfaceSamples sample_surface_with_normals(const TriangleMesh& mesh, Eigen::Index n,
                                                             std::uint64_t seed)
#if CLUTTEREST_DEFINE
{
  check_mesh(mesh, "sample_surface: mesh");
  CLUTTEREST_CHECK(n >= 0, "sample_surface: sample count must be >= 0, got " + std::to_string(n));
  const Eigen::VectorXd areas = face_areas(mesh);
  std::vector<double> cumulative(static_cast<std::size_t>(areas.size()));
  double total = 0.0;
  for (Eigen::Index f = 0; f < areas.size(); ++f) {
    total += areas[f];
    cumulative[static_cast<std::size_t>(f)] = total;
  }
  CLUTTEREST_CHECK(total > 0.0, "sample_surface: mesh has zero surface area");
  const Cloud normals = face_normals(mesh);

  SurfaceSamples out;
  out.points.resize(3, n);
  out.normals.resize(3, n);
  out.faces.resize(static_cast<std::size_t>(n));
  Rng rng(seed);
  for (Eigen::Index i = 0; i < n; ++i) {
    // Face with probability area / total: first cumulative area > u (zero-area faces never win).
    const double u = rng.uniform() * total;
    auto it = std::upper_bound(cumulative.begin(), cumulative.end(), u);
    if (it == cumulative.end()) --it;  // u rounded up to total
    while (it != cumulative.begin() && areas[it - cumulative.begin()] == 0.0) --it;
    const Eigen::Index f = it - cumulative.begin();
    // Uniform in the triangle: w = (1 - sqrt(r1), sqrt(r1) (1 - r2), sqrt(r1) r2).
    const double s = std::sqrt(rng.uniform());
    const double r2 = rng.uniform();
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)).cast<double>();
    const Eigen::Vector3d b = mesh.vertices.col(mesh.faces(1, f)).cast<double>();
    const Eigen::Vector3d c = mesh.vertices.col(mesh.faces(2, f)).cast<double>();
    out.points.col(i) = ((1.0 - s) * a + s * (1.0 - r2) * b + s * r2 * c).cast<float>();
    out.normals.col(i) = normals.col(f);
    out.faces[static_cast<std::size_t>(i)] = f;
  }
  return out;
}
#else
    ;
#endif

/// `n` points distributed uniformly over the surface of `mesh` (see sample_surface_with_normals).
inline Cloud sample_surface(const TriangleMesh& mesh, Eigen::Index n, std::uint64_t seed) {
  return sample_surface_with_normals(mesh, n, seed).points;
}

}  // namespace clutterest
