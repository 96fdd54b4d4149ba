#pragma once
// Rigid registration as a policy (docs/memory.md). Core code never aligns clouds itself: it asks
// a `Registration` policy (PCL's ICP / GICP in pcl/registration.hpp) and judges the answer with
// backend-independent measures from this header (inliers, RMSE, tilt).
//
// Convention: align(source, target, guess) returns T with T * source ~ target (T maps source
// points into the target's frame); `guess` is the initial T.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>

#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/geometry/kdtree.hpp"

namespace clutterest {

struct RegistrationResult {
  Pose transform = Pose::Identity();  ///< T with T * (scale * source) ~ target
  /// Similarity policies (pcl/registration.hpp's ScaledIcpRegistration): the source's scale;
  /// rigid policies leave 1.
  float scale = 1.0f;
  /// The backend's own score (PCL: mean squared distance of the source points to their nearest
  /// target point within the last correspondence distance, m^2); informative only: the memory's
  /// fitness check recomputes its own measures.
  double fitness = std::numeric_limits<double>::infinity();
  bool converged = false;
};

/// A registration policy: align(source, target, initial_guess) -> RegistrationResult.
/// Must be deterministic (same inputs, same output) and const-callable from several threads.
template <class R>
concept Registration = requires(const R r, const Cloud& source, const Cloud& target, const Pose& guess) {
  { r.align(source, target, guess) } -> std::convertible_to<RegistrationResult>;
};

/// Two registrations in a row: `second` starts from `first`'s result (for example GICP, whose
/// plane-to-plane cost pins the rotation, then point-to-point ICP, which pins the in-plane
/// translation that planes leave free). Converged when both are; the fitness is the second's.
template <Registration First, Registration Second>
struct ChainedRegistration {
  First first;
  Second second;

  RegistrationResult align(const Cloud& source, const Cloud& target, const Pose& guess) const {
    const RegistrationResult a = first.align(source, target, guess);
    if (!a.converged) return a;
    RegistrationResult b = second.align(source, target, a.transform);
    b.converged = b.converged && a.converged;
    return b;
  }
};

/// How well T * source lies on target.
struct AlignmentQuality {
  Eigen::Index inliers = 0;      ///< source points with a target point within inlier_distance
  float inlier_fraction = 0.0f;  ///< inliers / source points
  float inlier_rmse = std::numeric_limits<float>::infinity();  ///< m, over the inliers
  /// Mean over the source of min(d^2, r^2) / r^2 (r = inlier_distance): 0 for a perfect fit, 1
  /// when nothing fits; a truncated quadratic that ranks alignments by inliers and their error.
  float truncated_cost = 1.0f;
};

/// Inliers and RMSE of `transform * source` against the kd-tree of `target`.
inline AlignmentQuality alignment_quality(const Cloud& source, const KdTree& target, const Pose& transform,
                                          float inlier_distance) {
  check_cloud(source, "alignment_quality: source");
  CLUTTEREST_CHECK(inlier_distance > 0.0f && std::isfinite(inlier_distance),
                   "alignment_quality: inlier_distance must be positive, got " + std::to_string(inlier_distance));
  CLUTTEREST_CHECK(transform.matrix().allFinite(), "alignment_quality: transform is not finite");
  const float r2 = inlier_distance * inlier_distance;
  double sum = 0.0, cost = 0.0;
  AlignmentQuality q;
  for (Eigen::Index i = 0; i < source.cols(); ++i) {
    const Neighbor n = target.nearest(transform * Vec3(source.col(i)));
    if (n.squared_distance <= r2) {
      ++q.inliers;
      sum += static_cast<double>(n.squared_distance);
      cost += static_cast<double>(n.squared_distance / r2);
    } else {
      cost += 1.0;
    }
  }
  q.inlier_fraction = static_cast<float>(q.inliers) / static_cast<float>(source.cols());
  q.truncated_cost = static_cast<float>(cost / static_cast<double>(source.cols()));
  if (q.inliers > 0) q.inlier_rmse = static_cast<float>(std::sqrt(sum / static_cast<double>(q.inliers)));
  return q;
}

/// Angle (rad) of the rotation part of a pose.
inline float rotation_angle(const Pose& p) {
  const double c = 0.5 * (static_cast<double>(p.linear().trace()) - 1.0);
  return static_cast<float>(std::acos(std::clamp(c, -1.0, 1.0)));
}

/// Angle (rad) between the rotated z axis and z: how far a pose tips an upright object.
inline float tilt_angle(const Pose& p) {
  return static_cast<float>(std::acos(std::clamp(static_cast<double>(p.linear()(2, 2)), -1.0, 1.0)));
}

/// Difference of two rigid motions, measured where it matters: the rotation angle of
/// a^-1 * b and the distance between a(point) and b(point) (a motion's translation alone depends
/// on where the world origin is).
struct PoseError {
  float translation = 0.0f;  ///< m, |a(point) - b(point)|
  float rotation = 0.0f;     ///< rad
};

inline PoseError pose_error(const Pose& a, const Pose& b, const Vec3& point) {
  PoseError e;
  e.translation = (a * point - b * point).norm();
  e.rotation = rotation_angle(Pose(a.inverse(Eigen::Isometry) * b));
  return e;
}

}  // namespace clutterest
