#pragma once
// Basic types: clouds are batched, column-major 3 x N float matrices; poses are rigid transforms.
// Units are metres and radians; frames are right-handed, z up, table top at z = 0.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"

namespace clutterest {

using Vec3 = Eigen::Vector3f;
using Vec2 = Eigen::Vector2f;
using Mat3 = Eigen::Matrix3f;

/// A point cloud: one point per column (float32, metres).
using Cloud = Eigen::Matrix<float, 3, Eigen::Dynamic>;

/// Per-point scalars (uncertainties, confidences), one per cloud column.
using Scalars = Eigen::VectorXf;

/// A rigid transform (rotation + translation), float32.
using Pose = Eigen::Isometry3f;

/// Pose from a translation and a rotation about z (yaw, radians).
inline Pose pose_from_xyz_yaw(const Vec3& t, float yaw) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisf(yaw, Vec3::UnitZ()).toRotationMatrix();
  p.translation() = t;
  return p;
}

/// Applies a pose to every column of a cloud.
inline Cloud transform(const Pose& pose, const Cloud& cloud) {
  Cloud out = (pose.linear() * cloud).colwise() + pose.translation();
  return out;
}

/// True when every coordinate of the cloud is finite.
inline bool all_finite(const Cloud& cloud) { return cloud.allFinite(); }

/// Throws clutterest::Error unless `cloud` is non-empty and finite. `name` names the input.
inline void check_cloud(const Cloud& cloud, const std::string& name, Eigen::Index min_points = 1) {
  CLUTTEREST_CHECK(cloud.cols() >= min_points, name + " needs at least " + std::to_string(min_points) +
                                                   " points, got " + std::to_string(cloud.cols()));
  CLUTTEREST_CHECK(cloud.allFinite(), name + " contains NaN or infinite coordinates");
}

}  // namespace clutterest
