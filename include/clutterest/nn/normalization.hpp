#pragma once
// Input normalisation of the networks: the one definition used by training and by inference.
//
// Given an object's partial cloud in its object frame (geometry/object_frame.hpp: origin at the
// partial's centroid, x along the footprint's major axis, z up) and the table height in that
// frame (table_z = -frame.centroid.z(); NaN when unknown):
//   B      = axis-aligned bounding box of the partial points; when table_z is finite and below
//            B's bottom (and settings.extend_to_table), B's bottom is lowered to table_z, because
//            objects stand on the table.
//   center = centre of B
//   scale  = (longest side of B) / settings.fill, at least settings.min_scale
//   normalize(p)   = (p - center) / scale
//   denormalize(q) = q * scale + center           (the exact inverse)
// With fill = 1 the box B fits exactly in the unit cube [-0.5, 0.5]^3, its longest side spanning
// it. Scale factors (estimate/scale_estimator.hpp) and shape proposals live in these units.

#include <cmath>
#include <limits>

#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"

namespace clutterest::nn {

struct NormalizationSettings {
  bool extend_to_table = true;  ///< lower the box to the table plane (objects stand on it)
  float fill = 1.0f;            ///< longest side of B in normalised units
  float min_scale = 1e-3f;      ///< metres; guards single points and degenerate clouds
};

struct Normalization {
  Vec3 center = Vec3::Zero();  ///< object frame, metres
  float scale = 1.0f;          ///< metres per normalised unit

  Cloud normalize(const Cloud& p) const { return ((p.colwise() - center) / scale).eval(); }
  Cloud denormalize(const Cloud& q) const { return ((q * scale).colwise() + center).eval(); }
  Vec3 normalize(const Vec3& p) const { return (p - center) / scale; }
  Vec3 denormalize(const Vec3& q) const { return q * scale + center; }
};

/// The normalisation of an object-frame partial cloud (see the file comment).
inline Normalization compute_normalization(const Cloud& object_points,
                                           float table_z = std::numeric_limits<float>::quiet_NaN(),
                                           const NormalizationSettings& s = {}) {
  check_cloud(object_points, "compute_normalization: cloud");
  CLUTTEREST_CHECK(s.fill > 0.0f && s.min_scale > 0.0f, "compute_normalization: fill and min_scale must be positive");
  Vec3 lo = object_points.rowwise().minCoeff();
  const Vec3 hi = object_points.rowwise().maxCoeff();
  if (s.extend_to_table && std::isfinite(table_z) && table_z < lo.z()) lo.z() = table_z;
  Normalization n;
  n.center = 0.5f * (lo + hi);
  n.scale = std::max((hi - lo).maxCoeff() / s.fill, s.min_scale);
  return n;
}

}  // namespace clutterest::nn
