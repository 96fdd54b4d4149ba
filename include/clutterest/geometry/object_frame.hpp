#pragma once
// The object frame (docs/method.md step 2): origin at the partial cloud's centroid, x axis
// along the footprint's major principal axis (yaw about world z), z up.

#include <cmath>

#include "clutterest/core/types.hpp"

namespace clutterest {

struct ObjectFrame {
  Vec3 centroid = Vec3::Zero();  ///< world frame, metres
  float yaw = 0.0f;              ///< radians, in (-pi/2, pi/2]

  /// Object -> world.
  Pose to_world() const { return pose_from_xyz_yaw(centroid, yaw); }
  /// World -> object (the exact inverse of to_world()).
  Pose to_object() const { return to_world().inverse(Eigen::Isometry); }
};

/// The frame of a partial cloud: centroid, and yaw of the major principal axis of its x-y
/// footprint. For the footprint covariance [[sxx, sxy], [sxy, syy]] that axis is at
/// yaw = atan2(2 sxy, sxx - syy) / 2 (closed form; yaw = 0 for an isotropic footprint).
inline ObjectFrame object_frame(const Cloud& cloud) {
  check_cloud(cloud, "object_frame: cloud");
  ObjectFrame f;
  const Eigen::Vector3d c = cloud.cast<double>().rowwise().mean();
  f.centroid = c.cast<float>();
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
    const double dx = static_cast<double>(cloud(0, i)) - c.x();
    const double dy = static_cast<double>(cloud(1, i)) - c.y();
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  // (Closed form rather than Eigen's SelfAdjointEigenSolver, whose 2x2 Householder step trips
  // GCC 12's maybe-uninitialized warning with AVX-512.)
  double yaw = 0.5 * std::atan2(2.0 * sxy, sxx - syy);  // in [-pi/2, pi/2]
  const double pi = 3.14159265358979323846;
  if (yaw <= -pi / 2) yaw += pi;
  f.yaw = static_cast<float>(yaw);
  if (f.yaw <= static_cast<float>(-pi / 2)) f.yaw = static_cast<float>(pi / 2);
  return f;
}

}  // namespace clutterest
