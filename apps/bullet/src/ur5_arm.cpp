#include "ur5_arm.hpp"

#include <algorithm>

namespace clutterest::bullet {

btTransform to_bt(const Pose3d& p) {
  const Eigen::Matrix3d& r = p.linear();
  btMatrix3x3 m(btScalar(r(0, 0)), btScalar(r(0, 1)), btScalar(r(0, 2)),  //
                btScalar(r(1, 0)), btScalar(r(1, 1)), btScalar(r(1, 2)),  //
                btScalar(r(2, 0)), btScalar(r(2, 1)), btScalar(r(2, 2)));
  return btTransform(m, to_bt(Eigen::Vector3d(p.translation())));
}

Pose3d from_bt(const btTransform& t) {
  Pose3d p = Pose3d::Identity();
  const btMatrix3x3& m = t.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p.linear()(r, c) = m[r][c];
  p.translation() = from_bt(t.getOrigin());
  return p;
}

namespace {

// UR5 link masses (kg) and capsule radii (m, approximate housings).
constexpr double kLinkMass[6] = {3.7, 8.393, 2.275, 1.219, 1.219, 0.1879};
constexpr double kLinkRadius[6] = {0.060, 0.054, 0.045, 0.040, 0.040, 0.0375};

struct Part {
  Eigen::Vector3d p0, p1;
  double radius;  // capsule radius, or the box half width when box = true
  double mass;
  bool box;
};

// Combined centre of mass and diagonal inertia (about it, J_k axes) of axis-aligned solid
// cylinders / boxes.
void mass_properties(const std::vector<Part>& parts, Eigen::Vector3d& com, Eigen::Vector3d& inertia) {
  double m = 0.0;
  com.setZero();
  for (const Part& p : parts) {
    com += p.mass * 0.5 * (p.p0 + p.p1);
    m += p.mass;
  }
  com /= m;
  inertia.setZero();
  for (const Part& p : parts) {
    const Eigen::Vector3d axis = (p.p1 - p.p0).cwiseAbs();
    const double l = axis.norm();
    const Eigen::Vector3d c = 0.5 * (p.p0 + p.p1) - com;
    for (int i = 0; i < 3; ++i) {
      const bool along = axis[i] > 0.5 * l;
      double own;
      if (p.box) {
        const double a = 2 * p.radius;
        own = along ? p.mass * (a * a + a * a) / 12.0 : p.mass * (a * a + l * l) / 12.0;
      } else {
        const double r = p.radius;
        own = along ? 0.5 * p.mass * r * r : p.mass * (3 * r * r + l * l) / 12.0;
      }
      // Parallel axis: distance of the part's centre from the axis i through the COM.
      const double d2 = c.squaredNorm() - c[i] * c[i];
      inertia[i] += own + p.mass * d2;
    }
  }
}

}  // namespace

Ur5Arm::Ur5Arm(btMultiBodyDynamicsWorld* world, const Ur5Settings& settings, const Ur5Kinematics& kin, double time_step,
               int group, int mask)
    : world_(world), settings_(settings), kin_(kin) {
  const DhTable& dh = kin_.settings.dh;
  position_gain_ = settings_.position_gain;
  velocity_gain_ = settings_.velocity_gain;

  // Geometry of each link in its joint frame J_k.
  std::array<std::vector<Part>, 6> parts;
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  parts[0] = {{o, Eigen::Vector3d(0, 0, dh.d[0]), kLinkRadius[0], kLinkMass[0], false}};
  parts[1] = {{o, Eigen::Vector3d(dh.a[1], 0, 0), kLinkRadius[1], kLinkMass[1], false}};
  parts[2] = {{o, Eigen::Vector3d(dh.a[2], 0, 0), kLinkRadius[2], kLinkMass[2], false}};
  parts[3] = {{o, Eigen::Vector3d(0, 0, dh.d[3]), kLinkRadius[3], kLinkMass[3], false}};
  parts[4] = {{o, Eigen::Vector3d(0, 0, dh.d[4]), kLinkRadius[4], kLinkMass[4], false}};
  parts[5] = {{o, Eigen::Vector3d(0, 0, dh.d[5]), kLinkRadius[5], kLinkMass[5], false},
              {Eigen::Vector3d(0, 0, dh.d[5]), Eigen::Vector3d(0, 0, dh.d[5] + settings_.tool_length),
               0.5 * settings_.tool_width, settings_.tool_mass, true}};

  body_ = new btMultiBody(6, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true, /*canSleep=*/false);
  body_->setBaseWorldTransform(to_bt(settings_.base));
  body_->setHasSelfCollision(false);
  body_->setLinearDamping(0.0);
  body_->setAngularDamping(0.0);
  body_->setUseGyroTerm(true);

  std::array<Eigen::Vector3d, 6> inertia;
  for (int k = 0; k < 6; ++k) mass_properties(parts[k], com_[k], inertia[k]);
  for (int k = 0; k < 6; ++k) {
    double mass = 0.0;
    for (const Part& p : parts[k]) mass += p.mass;
    btQuaternion rot_parent_to_this(0, 0, 0, 1);
    btVector3 parent_com_to_pivot(0, 0, 0);
    if (k > 0) {
      // J_k(0) = J_{k-1} * Tz(d_k) * Tx(a_k) * Rx(alpha_k) (DH row k, 0-based).
      rot_parent_to_this = btQuaternion(btVector3(1, 0, 0), btScalar(-dh.alpha[k - 1]));
      parent_com_to_pivot = to_bt(Eigen::Vector3d(dh.a[k - 1], 0, dh.d[k - 1]) - com_[k - 1]);
    }
    body_->setupRevolute(k, btScalar(mass), to_bt(inertia[k]), k - 1, rot_parent_to_this, btVector3(0, 0, 1),
                         parent_com_to_pivot, to_bt(com_[k]), true);
  }
  body_->finalizeMultiDof();
  world_->addMultiBody(body_);

  for (int k = 0; k < 6; ++k) {
    auto compound = std::make_unique<btCompoundShape>();
    for (const Part& p : parts[k]) {
      const Eigen::Vector3d mid = 0.5 * (p.p0 + p.p1) - com_[k];
      const Eigen::Vector3d axis = p.p1 - p.p0;
      const double l = axis.norm();
      std::unique_ptr<btCollisionShape> child;
      if (p.box) {
        child = std::make_unique<btBoxShape>(btVector3(btScalar(p.radius), btScalar(p.radius), btScalar(0.5 * l)));
      } else if (std::abs(axis.x()) > 0.5 * l) {
        child = std::make_unique<btCapsuleShapeX>(btScalar(p.radius), btScalar(l));
      } else {
        child = std::make_unique<btCapsuleShapeZ>(btScalar(p.radius), btScalar(l));
      }
      btTransform t;
      t.setIdentity();
      t.setOrigin(to_bt(mid));
      compound->addChildShape(t, child.get());
      shapes_.push_back(std::move(child));
      // View-check capsules (a box as its circumscribed capsule).
      segments_[k].push_back({p.p0, p.p1, p.box ? p.radius * std::sqrt(2.0) : p.radius});
    }
    auto* collider = new btMultiBodyLinkCollider(body_, k);
    collider->setCollisionShape(compound.get());
    collider->setFriction(0.5);
    collider->setRestitution(0.0);
    shapes_.push_back(std::move(compound));
    // Only the wrists and the tool (links 3-5, the end that moves among the objects) collide;
    // shoulder, upper arm and forearm travel high above the heap. Colliding there too would put
    // their large AABBs into the heap's simulation islands and keep waking sleeping objects.
    world_->addCollisionObject(collider, group, k >= 3 ? mask : 0);
    body_->getLink(k).m_collider = collider;
    colliders_[k] = collider;
  }

  for (int k = 0; k < 6; ++k) {
    limits_[k] = new btMultiBodyJointLimitConstraint(body_, k, btScalar(kin_.settings.lower[k]),
                                                     btScalar(kin_.settings.upper[k]));
    world_->addMultiBodyConstraint(limits_[k]);
    motors_[k] = new btMultiBodyJointMotor(body_, k, 0, 0.0, btScalar(settings_.max_torque[k] * time_step));
    world_->addMultiBodyConstraint(motors_[k]);
  }
  teleport(Joints::Zero());
}

Ur5Arm::~Ur5Arm() {
  for (int k = 0; k < 6; ++k) {
    world_->removeMultiBodyConstraint(motors_[k]);
    delete motors_[k];
    world_->removeMultiBodyConstraint(limits_[k]);
    delete limits_[k];
  }
  for (int k = 0; k < 6; ++k) {
    world_->removeCollisionObject(colliders_[k]);
    delete colliders_[k];
  }
  world_->removeMultiBody(body_);
  delete body_;
}

void Ur5Arm::teleport(const Joints& q) {
  for (int k = 0; k < 6; ++k) {
    body_->setJointPos(k, btScalar(q[k]));
    body_->setJointVel(k, 0.0);
  }
  btAlignedObjectArray<btQuaternion> world_to_local;
  btAlignedObjectArray<btVector3> local_origin;
  body_->forwardKinematics(world_to_local, local_origin);
  body_->updateCollisionObjectWorldTransforms(world_to_local, local_origin);
  set_targets(q, Joints::Zero());
}

void Ur5Arm::set_targets(const Joints& q, const Joints& qd) {
  target_ = q;
  for (int k = 0; k < 6; ++k) {
    motors_[k]->setPositionTarget(btScalar(q[k]), btScalar(position_gain_));
    motors_[k]->setVelocityTarget(btScalar(qd[k]), btScalar(velocity_gain_));
  }
}

Joints Ur5Arm::joints() const {
  Joints q;
  for (int k = 0; k < 6; ++k) q[k] = body_->getJointPos(k);
  return q;
}

Joints Ur5Arm::velocities() const {
  Joints v;
  for (int k = 0; k < 6; ++k) v[k] = body_->getJointVel(k);
  return v;
}

Pose3d Ur5Arm::frame(int i) const {
  CLUTTEREST_CHECK(i >= 0 && i <= 6, "Ur5Arm::frame: index must be in [0, 6], got " + std::to_string(i));
  if (i == 0) return settings_.base;
  const int k = i - 1;  // DH frame i = J_{i-1} * Tz(d_i) * Tx(a_i) * Rx(alpha_i)
  const DhTable& dh = kin_.settings.dh;
  Pose3d jk = from_bt(colliders_[k]->getWorldTransform()) * Eigen::Translation3d(-com_[k]);
  return jk * Eigen::Translation3d(0, 0, dh.d[k]) * Eigen::Translation3d(dh.a[k], 0, 0) *
         Eigen::AngleAxisd(dh.alpha[k], Eigen::Vector3d::UnitX());
}

Pose3d Ur5Arm::tool_tip() const { return frame(6) * Eigen::Translation3d(0, 0, settings_.tool_length); }

std::vector<LinkSegment> Ur5Arm::world_segments() const {
  std::vector<LinkSegment> out;
  for (int k = 0; k < 6; ++k) {
    const Pose3d jk = from_bt(colliders_[k]->getWorldTransform()) * Eigen::Translation3d(-com_[k]);
    for (const LinkSegment& s : segments_[k]) out.push_back({jk * s.p0, jk * s.p1, s.radius});
  }
  return out;
}

bool Ur5Arm::owns(const btCollisionObject* o) const {
  return std::find(colliders_.begin(), colliders_.end(), o) != colliders_.end();
}

}  // namespace clutterest::bullet
