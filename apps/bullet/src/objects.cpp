// BulletWorld: the objects' rigid bodies (hulls, mass properties), off-table bookkeeping, heights.

#include <algorithm>
#include <cmath>
#include <limits>

#include "world_impl.hpp"

namespace clutterest::bullet {

using namespace detail;

namespace {

Pose to_pose(const btTransform& t) {
  const Pose3d p = from_bt(t);
  Pose out = Pose::Identity();
  out.linear() = p.linear().cast<float>();
  out.translation() = p.translation().cast<float>();
  return out;
}

btTransform to_bt_pose(const Pose& p) {
  Pose3d d = Pose3d::Identity();
  d.linear() = p.linear().cast<double>();
  d.translation() = p.translation().cast<double>();
  return to_bt(d);
}

// Solid mass properties of a closed, outward-oriented mesh of uniform density: volume,
// centroid and the diagonal of the inertia tensor about the centroid (object axes) per kg.
// Signed tetrahedra from the origin: for (0, a, b, c), int p p^T dV =
// det/120 (a a^T + b b^T + c c^T + s s^T) with s = a + b + c. Falls back to the bounding box
// for meshes that are not closed (volume <= 0).
struct MassProperties {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d inertia_per_kg = Eigen::Vector3d::Zero();
};

MassProperties mass_properties(const TriangleMesh& mesh) {
  double vol = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)).cast<double>();
    const Eigen::Vector3d b = mesh.vertices.col(mesh.faces(1, f)).cast<double>();
    const Eigen::Vector3d c = mesh.vertices.col(mesh.faces(2, f)).cast<double>();
    const double det = a.dot(b.cross(c));
    vol += det / 6.0;
    first += det / 24.0 * (a + b + c);
    const Eigen::Vector3d sum = a + b + c;
    second += det / 120.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + sum * sum.transpose());
  }
  MassProperties m;
  const Eigen::AlignedBox3f box = bounds(mesh);
  if (!(vol > 1e-12)) {
    const Eigen::Vector3d e = box.sizes().cast<double>();
    m.centroid = box.center().cast<double>();
    m.inertia_per_kg =
        Eigen::Vector3d(e.y() * e.y() + e.z() * e.z(), e.x() * e.x() + e.z() * e.z(), e.x() * e.x() + e.y() * e.y()) /
        12.0;
    return m;
  }
  m.centroid = first / vol;
  const Eigen::Matrix3d cov = second / vol - m.centroid * m.centroid.transpose();  // per unit mass
  const Eigen::Matrix3d inertia = cov.trace() * Eigen::Matrix3d::Identity() - cov;
  m.inertia_per_kg = inertia.diagonal().cwiseMax(1e-9);
  return m;
}

// At most `k` of the points: farthest-point sampling from the point farthest from the centroid
// (deterministic; keeps the extremes, so the hull of the subset stays close to the full hull).
Cloud thin_points(const Cloud& pts, int k) {
  const Eigen::Index n = pts.cols();
  if (k <= 0 || n <= k) return pts;
  const Vec3 c = pts.rowwise().mean();
  Eigen::VectorXf d2 = (pts.colwise() - c).colwise().squaredNorm().transpose();
  Eigen::Index next = 0;
  d2.maxCoeff(&next);
  d2.setConstant(std::numeric_limits<float>::infinity());
  Cloud out(3, k);
  for (int j = 0; j < k; ++j) {
    out.col(j) = pts.col(next);
    d2 = d2.cwiseMin((pts.colwise() - pts.col(next)).colwise().squaredNorm().transpose());
    d2.maxCoeff(&next);
  }
  return out;
}

}  // namespace

int BulletWorld::Impl::add_object(const ObjectModel& model, const Pose& pose) {
  check_mesh(model.mesh, "object '" + model.name + "' mesh");
  CLUTTEREST_CHECK(model.mass > 0 && std::isfinite(model.mass),
                   "object '" + model.name + "' must have a positive mass, got " + std::to_string(model.mass));
  CLUTTEREST_CHECK(pose.matrix().allFinite(), "object '" + model.name + "' pose is not finite");
  for (std::size_t p = 0; p < model.convex_parts.size(); ++p) {
    check_mesh(model.convex_parts[p], "object '" + model.name + "' convex part " + std::to_string(p));
  }
  const auto& ph = settings.physics;
  Object o;
  o.model = model;
  // One btConvexHullShape per convex part (the mesh itself if no parts are given).
  std::vector<const Cloud*> parts;
  if (model.convex_parts.empty()) {
    parts.push_back(&model.mesh.vertices);
  } else {
    for (const auto& p : model.convex_parts) parts.push_back(&p.vertices);
  }
  // The rigid body's frame sits at the centre of mass (object frame shifted by `com`).
  const MassProperties mp = mass_properties(model.mesh);
  o.com = mp.centroid.cast<float>();
  for (const Cloud* pts : parts) {
    const Cloud kept = thin_points(*pts, ph.max_hull_vertices).colwise() - o.com;
    auto hull = std::make_unique<btConvexHullShape>();
    for (Eigen::Index i = 0; i < kept.cols(); ++i) {
      hull->addPoint(btVector3(kept(0, i), kept(1, i), kept(2, i)), false);
    }
    hull->recalcLocalAabb();
    hull->optimizeConvexHull();
    hull->setMargin(btScalar(ph.collision_margin));
    if (hull->getNumPoints() <= ph.polyhedral_max_vertices) hull->initializePolyhedralFeatures();
    o.shapes.push_back(std::move(hull));
  }
  btCollisionShape* root = o.shapes.front().get();
  if (o.shapes.size() > 1) {
    auto compound = std::make_unique<btCompoundShape>(true, static_cast<int>(o.shapes.size()));
    btTransform id;
    id.setIdentity();
    for (auto& s : o.shapes) compound->addChildShape(id, s.get());
    root = compound.get();
    o.shapes.push_back(std::move(compound));
  }
  const double m = model.mass;
  const btVector3 inertia = to_bt(Eigen::Vector3d(m * mp.inertia_per_kg));
  btRigidBody::btRigidBodyConstructionInfo info(btScalar(m), nullptr, root, inertia);
  info.m_startWorldTransform = to_bt_pose(pose * Eigen::Translation3f(o.com));
  info.m_friction = btScalar(ph.friction);
  info.m_rollingFriction = btScalar(ph.rolling_friction);
  info.m_spinningFriction = btScalar(ph.spinning_friction);
  info.m_restitution = btScalar(ph.restitution);
  info.m_linearDamping = btScalar(ph.linear_damping);
  info.m_angularDamping = btScalar(ph.angular_damping);
  info.m_linearSleepingThreshold = btScalar(ph.sleep_linear);
  info.m_angularSleepingThreshold = btScalar(ph.sleep_angular);
  o.body = std::make_unique<btRigidBody>(info);
  o.inertia = inertia;
  const int index = static_cast<int>(objects.size());
  o.body->setUserIndex(index);
  o.body->setActivationState(ACTIVE_TAG);
  o.pose = pose;
  world->addRigidBody(o.body.get(), kObjectGroup, kTableGroup | kObjectGroup | kArmGroup);
  objects.push_back(std::move(o));
  return index;
}

Pose BulletWorld::Impl::object_pose(int i) const {
  const Object& o = objects[static_cast<std::size_t>(i)];
  return o.off_table ? o.pose : to_pose(o.body->getWorldTransform()) * Eigen::Translation3f(-o.com);
}

void BulletWorld::Impl::mark_off(int i) {
  Object& o = objects[static_cast<std::size_t>(i)];
  if (o.off_table) return;
  o.pose = object_pose(i);
  world->removeRigidBody(o.body.get());
  o.off_table = true;
}

/// Objects that fell below the table top are removed at once (they would fall forever).
int BulletWorld::Impl::remove_fallen() {
  int n = 0;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].off_table) continue;
    if (objects[i].body->getWorldTransform().getOrigin().z() < -0.05f) {
      mark_off(static_cast<int>(i));
      ++n;
    }
  }
  return n;
}

/// Objects whose centre lies outside the workspace footprint count as off the table.
int BulletWorld::Impl::remove_outside() {
  int n = remove_fallen();
  const float h = settings.workspace_half;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].off_table) continue;
    const btVector3 c = objects[i].body->getWorldTransform().getOrigin();
    if (std::abs(c.x()) > h || std::abs(c.y()) > h) {
      mark_off(static_cast<int>(i));
      ++n;
    }
  }
  return n;
}

int BulletWorld::Impl::count_off() const {
  int n = 0;
  for (const Object& o : objects) n += o.off_table ? 1 : 0;
  return n;
}

/// Highest point of the on-table objects whose footprint overlaps [lo, hi] (x, y); 0 if none.
float BulletWorld::Impl::top_over(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi) const {
  float top = 0.0f;
  for (const Object& o : objects) {
    if (o.off_table) continue;
    btVector3 amin, amax;
    o.body->getAabb(amin, amax);
    if (amax.x() < lo.x() || amin.x() > hi.x() || amax.y() < lo.y() || amin.y() > hi.y()) continue;
    top = std::max(top, static_cast<float>(amax.z()));
  }
  return top;
}

float BulletWorld::Impl::top_all() const {
  const float inf = std::numeric_limits<float>::infinity();
  return top_over(Eigen::Vector2f(-inf, -inf), Eigen::Vector2f(inf, inf));
}

}  // namespace clutterest::bullet
