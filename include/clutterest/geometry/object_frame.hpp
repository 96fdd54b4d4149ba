#pragma once
// The object frame (DESIGN.md section 1, step 2): origin at the partial cloud's centroid, x axis
// along the footprint's major principal axis (yaw about world z), z up.

#include <Eigen/Eigenvalues>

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

/// The frame of a partial cloud: centroid, and yaw from the principal axes of its x-y footprint.
inline ObjectFrame object_frame(const Cloud& cloud) {
  check_cloud(cloud, "object_frame: cloud");
  ObjectFrame f;
  const Eigen::Vector3d c = cloud.cast<double>().rowwise().mean();
  f.centroid = c.cast<float>();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
    const Eigen::Vector2d d = cloud.col(i).head<2>().cast<double>() - c.head<2>();
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d major = eig.eigenvectors().col(1);  // largest eigenvalue last
  double yaw = std::atan2(major.y(), major.x());
  const double pi = 3.14159265358979323846;
  if (yaw <= -pi / 2) yaw += pi;
  if (yaw > pi / 2) yaw -= pi;
  f.yaw = static_cast<float>(yaw);
  return f;
}

}  // namespace clutterest
