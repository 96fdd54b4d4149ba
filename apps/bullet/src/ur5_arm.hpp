#pragma once
// The simulated UR5: a fixed-base btMultiBody built from the DH table (internal to the adapter).
//
// Bullet link k (0..5) carries DH joint k + 1. Its body frame is the "joint frame"
// J_k = (DH frame k) * Rz(theta_{k+1}): origin on joint axis k + 1, z along that axis. The link's
// centre of mass sits at a constant offset c_k in J_k, and
//   J_{k+1} = J_k * Tz(d_{k+1}) * Tx(a_{k+1}) * Rx(alpha_{k+1}) * Rz(theta_{k+2}),
// so the revolute joint k + 1 has axis z, pivot (a_k, 0, d_k) in J_{k-1} and the zero-angle
// rotation Rx(alpha_k) with respect to its parent. The flange is J_5 * Tz(d6); the pusher tool
// (a box along the flange's z) belongs to the last link's compound collision shape.

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <array>
#include <memory>
#include <vector>

#include "clutterest_bullet/bullet_world.hpp"
#include "clutterest_bullet/ur5_kinematics.hpp"

namespace clutterest::bullet {

inline btVector3 to_bt(const Eigen::Vector3d& v) {
  return btVector3(btScalar(v.x()), btScalar(v.y()), btScalar(v.z()));
}
inline Eigen::Vector3d from_bt(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btTransform to_bt(const Pose3d& p);
Pose3d from_bt(const btTransform& t);

/// A capsule segment of an arm link (in the link's joint frame J_k), for the view check.
struct LinkSegment {
  Eigen::Vector3d p0, p1;
  double radius = 0.0;
};

class Ur5Arm {
 public:
  Ur5Arm(btMultiBodyDynamicsWorld* world, const Ur5Settings& settings, const Ur5Kinematics& kin, double time_step,
         int group, int mask);
  ~Ur5Arm();
  Ur5Arm(const Ur5Arm&) = delete;
  Ur5Arm& operator=(const Ur5Arm&) = delete;

  /// Instant placement: joint positions, zero velocities, motor targets = q.
  void teleport(const Joints& q);
  /// Motor position targets and velocity feed-forward.
  void set_targets(const Joints& q, const Joints& qd);

  Joints joints() const;
  Joints velocities() const;
  const Joints& target() const { return target_; }

  /// World pose of DH frame i (0..6), from the simulated link transforms.
  Pose3d frame(int i) const;
  Pose3d tool_tip() const;
  /// World-frame capsules of all links (tool included).
  std::vector<LinkSegment> world_segments() const;

  const btCollisionObject* tool_collider() const { return colliders_[5]; }
  bool owns(const btCollisionObject* o) const;

 private:
  btMultiBodyDynamicsWorld* world_;
  Ur5Settings settings_;
  Ur5Kinematics kin_;
  btMultiBody* body_ = nullptr;
  std::array<btMultiBodyLinkCollider*, 6> colliders_{};
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::array<btMultiBodyJointMotor*, 6> motors_{};
  std::array<btMultiBodyJointLimitConstraint*, 6> limits_{};
  std::array<Eigen::Vector3d, 6> com_{};              ///< c_k in J_k
  std::array<std::vector<LinkSegment>, 6> segments_;  ///< in J_k
  Joints target_ = Joints::Zero();
  double position_gain_ = 0.2, velocity_gain_ = 1.0;
};

}  // namespace clutterest::bullet
