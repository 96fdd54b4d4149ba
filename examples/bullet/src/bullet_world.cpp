#include "clutterest_bullet/bullet_world.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <utility>

#include "clutterest/core/random.hpp"
#include "clutterest/sensing/rasterizer.hpp"
#include "ur5_arm.hpp"

namespace clutterest::bullet {

namespace {

// Collision filter groups.
constexpr int kTableGroup = 1 << 6;
constexpr int kObjectGroup = 1 << 7;
constexpr int kArmGroup = 1 << 8;

double cpu_seconds_since(std::clock_t c0) { return static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC; }

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string metres(double v) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(3);
  s << v << " m";
  return s.str();
}

std::string fmt(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(3);
  s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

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
    m.inertia_per_kg = Eigen::Vector3d(e.y() * e.y() + e.z() * e.z(), e.x() * e.x() + e.z() * e.z(),
                                       e.x() * e.x() + e.y() * e.y()) / 12.0;
    return m;
  }
  m.centroid = first / vol;
  const Eigen::Matrix3d cov = second / vol - m.centroid * m.centroid.transpose();  // per unit mass
  const Eigen::Matrix3d inertia = cov.trace() * Eigen::Matrix3d::Identity() - cov;
  m.inertia_per_kg = inertia.diagonal().cwiseMax(1e-9);
  return m;
}

// Bullet's deactivation time is a process-wide global. Worlds may be built on several threads
// (one world per thread is fine): write it under a lock and only when it changes, so worlds
// that share the setting never race on it.
void set_deactivation_time(double seconds) {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  if (gDeactivationTime != btScalar(seconds)) gDeactivationTime = btScalar(seconds);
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

// Smooth 0 -> 1 profile with zero end velocities: 3 t^2 - 2 t^3.
double smoothstep(double t) { return t * t * (3.0 - 2.0 * t); }

bool point_in_view(const Camera& cam, const Eigen::Vector3d& p, double radius) {
  const Vec3 pc = cam.camera_to_world.inverse(Eigen::Isometry) * p.cast<float>();
  if (pc.z() + radius <= 0.0) return false;  // behind the camera
  const float z = std::max(pc.z(), 1e-3f);
  const auto& k = cam.intrinsics;
  const double ru = k.fx * radius / z, rv = k.fy * radius / z;
  const double u = k.fx * pc.x() / z + k.cx, v = k.fy * pc.y() / z + k.cy;
  return u > -0.5 - ru && u < k.width - 0.5 + ru && v > -0.5 - rv && v < k.height - 0.5 + rv;
}

}  // namespace

struct BulletWorld::Impl {
  struct Object {
    ObjectModel model;
    std::vector<std::unique_ptr<btCollisionShape>> shapes;  // children first, root last
    std::unique_ptr<btRigidBody> body;
    bool off_table = false;
    Pose pose = Pose::Identity();  // cached at removal
    Vec3 com = Vec3::Zero();       // centre of mass in the object frame (the body's origin)
  };

  Settings settings;
  Ur5Kinematics kin;
  Joints home = Joints::Zero();

  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<btBoxShape> table_shape;
  std::unique_ptr<btRigidBody> table;
  std::vector<std::unique_ptr<btBoxShape>> wall_shapes;  // temporary bin walls (generate)
  std::vector<std::unique_ptr<btRigidBody>> walls;
  std::unique_ptr<Ur5Arm> arm;
  std::vector<Object> objects;

  PushRecord last;
  int executed = 0;
  long long step_count = 0;
  std::uint64_t frames = 0;

  explicit Impl(Settings s) : settings(std::move(s)) {
    validate();
    build();
  }
  ~Impl() { destroy(); }

  void validate() const {
    const auto& ph = settings.physics;
    CLUTTEREST_CHECK(ph.time_step > 0 && ph.time_step <= 0.05 && std::isfinite(ph.time_step),
                     "PhysicsSettings::time_step must be in (0, 0.05] s, got " + std::to_string(ph.time_step));
    CLUTTEREST_CHECK(ph.solver_iterations > 0, "PhysicsSettings::solver_iterations must be positive");
    CLUTTEREST_CHECK(ph.max_hull_vertices == 0 || ph.max_hull_vertices >= 4,
                     "PhysicsSettings::max_hull_vertices must be 0 (keep all) or >= 4");
    CLUTTEREST_CHECK(ph.deactivation_time > 0 && std::isfinite(ph.deactivation_time),
                     "PhysicsSettings::deactivation_time must be positive");
    CLUTTEREST_CHECK(ph.rest_steps > 0, "PhysicsSettings::rest_steps must be positive");
    CLUTTEREST_CHECK(ph.collision_margin >= 0 && ph.collision_margin < 0.01,
                     "PhysicsSettings::collision_margin must be in [0, 0.01) m");
    CLUTTEREST_CHECK(settings.depth_noise >= 0.0f && std::isfinite(settings.depth_noise),
                     "BulletWorld::Settings::depth_noise must be >= 0");
    CLUTTEREST_CHECK(settings.workspace_half > 0.0f, "BulletWorld::Settings::workspace_half must be positive");
    settings.camera.validate();
    const auto& a = settings.arm;
    CLUTTEREST_CHECK(a.tool_length > 0 && a.tool_width > 0 && a.tool_mass > 0,
                     "Ur5Settings: tool length, width and mass must be positive");
    CLUTTEREST_CHECK(a.tool_speed > 0 && a.travel_speed > 0 && a.joint_speed > 0, "Ur5Settings: speeds must be positive");
    CLUTTEREST_CHECK(a.min_push_height > 0 && a.max_push_height >= a.min_push_height,
                     "Ur5Settings: need 0 < min_push_height <= max_push_height");
    CLUTTEREST_CHECK(a.approach_height > a.max_push_height,
                     "Ur5Settings: approach_height must exceed max_push_height");
    CLUTTEREST_CHECK(a.backoff_step > 0 && a.max_backoff >= 0, "Ur5Settings: backoff must be non-negative");
  }

  // ---- world lifetime ----------------------------------------------------------------------
  void build() {
    const auto& ph = settings.physics;
    config = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher = std::make_unique<btCollisionDispatcher>(config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btMultiBodyConstraintSolver>();
    world = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher.get(), broadphase.get(), solver.get(),
                                                        config.get());
    set_deactivation_time(ph.deactivation_time);
    world->setGravity(btVector3(0, 0, btScalar(-ph.gravity)));
    world->getSolverInfo().m_numIterations = ph.solver_iterations;
    world->getSolverInfo().m_splitImpulse = 1;
    world->setSynchronizeAllMotionStates(false);

    const float h = settings.workspace_half;
    table_shape = std::make_unique<btBoxShape>(btVector3(h, h, 0.025f));
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, table_shape.get());
    info.m_startWorldTransform.setIdentity();
    info.m_startWorldTransform.setOrigin(btVector3(0, 0, -0.025f));
    info.m_friction = btScalar(ph.friction);
    info.m_rollingFriction = btScalar(ph.rolling_friction);
    info.m_spinningFriction = btScalar(ph.spinning_friction);
    info.m_restitution = btScalar(ph.restitution);
    table = std::make_unique<btRigidBody>(info);
    table->setUserIndex(-1);
    world->addRigidBody(table.get(), kTableGroup, kObjectGroup);

    if (settings.with_arm) {
      arm = std::make_unique<Ur5Arm>(world.get(), settings.arm, kin, ph.time_step, kArmGroup, kObjectGroup);
      home = choose_home();
      arm->teleport(home);
    }
    step_count = 0;
    frames = 0;
    last = PushRecord{};
    executed = 0;
  }

  /// Four static walls around the square |x|, |y| <= side / 2 (inner faces there).
  void add_walls(double side, double height, double thickness) {
    remove_walls();
    const auto& ph = settings.physics;
    const double h = 0.5 * side, t = 0.5 * thickness;
    const double cx[4] = {h + t, -(h + t), 0.0, 0.0}, cy[4] = {0.0, 0.0, h + t, -(h + t)};
    for (int k = 0; k < 4; ++k) {
      const double ex = k < 2 ? t : h + 2 * t, ey = k < 2 ? h + 2 * t : t;
      wall_shapes.push_back(std::make_unique<btBoxShape>(btVector3(btScalar(ex), btScalar(ey), btScalar(0.5 * height))));
      btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, wall_shapes.back().get());
      info.m_startWorldTransform.setIdentity();
      info.m_startWorldTransform.setOrigin(btVector3(btScalar(cx[k]), btScalar(cy[k]), btScalar(0.5 * height)));
      info.m_friction = btScalar(ph.friction);
      info.m_restitution = btScalar(ph.restitution);
      walls.push_back(std::make_unique<btRigidBody>(info));
      walls.back()->setUserIndex(-1);
      world->addRigidBody(walls.back().get(), kTableGroup, kObjectGroup);
    }
  }

  /// Removes the bin walls and wakes every object so the heap can slump outwards.
  void remove_walls() {
    for (auto& w : walls) world->removeRigidBody(w.get());
    walls.clear();
    wall_shapes.clear();
    for (Object& o : objects) {
      if (!o.off_table) o.body->activate(true);
    }
  }

  /// Lowers the bin walls into the table at `speed` (m/s), starting level with the top of the
  /// heap, then removes them: the heap spreads as the walls sink instead of collapsing at once.
  /// Returns the simulation steps taken.
  int lower_walls(double speed, double height) {
    if (walls.empty()) return 0;
    const float inf = std::numeric_limits<float>::infinity();
    double top = std::min(height, static_cast<double>(top_over(Eigen::Vector2f(-inf, -inf), Eigen::Vector2f(inf, inf))));
    for (auto& w : walls) {  // static -> kinematic: moved by hand, pushing what leans on it
      world->removeRigidBody(w.get());
      w->setCollisionFlags(w->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
      w->setActivationState(DISABLE_DEACTIVATION);
      world->addRigidBody(w.get(), kTableGroup, kObjectGroup);
    }
    for (Object& o : objects)
      if (!o.off_table) o.body->activate(true);
    const double dz = speed * settings.physics.time_step;
    int steps = 0;
    while (top > 0.0) {
      top = std::max(0.0, top - dz);
      for (auto& w : walls) {
        btTransform t = w->getWorldTransform();
        t.setOrigin(btVector3(t.getOrigin().x(), t.getOrigin().y(), btScalar(top - 0.5 * height)));
        w->setWorldTransform(t);
        w->setInterpolationWorldTransform(t);
      }
      step();
      ++steps;
    }
    remove_walls();
    return steps;
  }

  void destroy() {
    for (auto& w : walls) world->removeRigidBody(w.get());
    walls.clear();
    wall_shapes.clear();
    for (Object& o : objects) {
      if (o.body && !o.off_table) world->removeRigidBody(o.body.get());
    }
    objects.clear();
    arm.reset();
    if (table) world->removeRigidBody(table.get());
    table.reset();
    table_shape.reset();
    world.reset();
    solver.reset();
    broadphase.reset();
    dispatcher.reset();
    config.reset();
  }

  // ---- objects -------------------------------------------------------------------------------
  int add_object(const ObjectModel& model, const Pose& pose) {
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
    const int index = static_cast<int>(objects.size());
    o.body->setUserIndex(index);
    o.body->setActivationState(ACTIVE_TAG);
    o.pose = pose;
    world->addRigidBody(o.body.get(), kObjectGroup, kTableGroup | kObjectGroup | kArmGroup);
    objects.push_back(std::move(o));
    return index;
  }

  Pose object_pose(int i) const {
    const Object& o = objects[static_cast<std::size_t>(i)];
    return o.off_table ? o.pose : to_pose(o.body->getWorldTransform()) * Eigen::Translation3f(-o.com);
  }

  void mark_off(int i) {
    Object& o = objects[static_cast<std::size_t>(i)];
    if (o.off_table) return;
    o.pose = object_pose(i);
    world->removeRigidBody(o.body.get());
    o.off_table = true;
  }

  /// Objects that fell below the table top are removed at once (they would fall forever).
  int remove_fallen() {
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
  int remove_outside() {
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

  void step() {
    world->stepSimulation(btScalar(settings.physics.time_step), 0, btScalar(settings.physics.time_step));
    ++step_count;
    remove_fallen();
  }

  std::vector<btTransform> snapshot() const {
    std::vector<btTransform> t;
    for (const Object& o : objects) t.push_back(o.body->getWorldTransform());
    return t;
  }

  /// At rest over a window: every awake object moved less than sleep_linear * window and turned
  /// less than sleep_angular * window since `before` (net motion, so contact jitter of compound
  /// shapes does not keep a heap "moving" forever).
  bool at_rest_since(const std::vector<btTransform>& before, double window) const {
    const auto& ph = settings.physics;
    const btScalar max_move = btScalar(ph.sleep_linear * window), max_turn = btScalar(ph.sleep_angular * window);
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const Object& o = objects[i];
      if (o.off_table || !o.body->isActive() || i >= before.size()) continue;
      const btTransform& now = o.body->getWorldTransform();
      if ((now.getOrigin() - before[i].getOrigin()).length() > max_move) return false;
      const btQuaternion dq = before[i].getRotation().inverse() * now.getRotation();
      if (dq.getAngleShortestPath() > max_turn) return false;
    }
    return true;
  }

  void put_to_sleep() {
    for (Object& o : objects) {
      if (o.off_table || !o.body->isActive()) continue;
      o.body->setLinearVelocity(btVector3(0, 0, 0));
      o.body->setAngularVelocity(btVector3(0, 0, 0));
      o.body->setActivationState(ISLAND_SLEEPING);
    }
  }

  SettleReport settle(int max_steps) {
    SettleReport r;
    const int window = settings.physics.rest_steps;
    std::vector<btTransform> before = snapshot();
    while (r.steps < max_steps) {
      step();
      ++r.steps;
      if (r.steps % window != 0) continue;
      if (at_rest_since(before, window * settings.physics.time_step)) {
        r.settled = true;
        put_to_sleep();
        break;
      }
      before = snapshot();
    }
    return r;
  }

  /// Highest point of the on-table objects whose footprint overlaps [lo, hi] (x, y); 0 if none.
  float top_over(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi) const {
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

  float top_all() const {
    const float inf = std::numeric_limits<float>::infinity();
    return top_over(Eigen::Vector2f(-inf, -inf), Eigen::Vector2f(inf, inf));
  }

  // ---- arm geometry --------------------------------------------------------------------------
  /// World-frame flange pose for a tool-down tip at `tip` (tool axis = world -z), the flange's x
  /// axis radial from the base (keeps wrist 3 near its home angle along a path).
  Pose3d flange_for_tip(const Eigen::Vector3d& tip) const {
    const Ur5Settings& a = settings.arm;
    Eigen::Vector3d radial = tip - a.base.translation();
    radial.z() = 0.0;
    if (radial.norm() < 1e-6) radial = Eigen::Vector3d::UnitX();
    return flange_pose_with_axis(tip + Eigen::Vector3d(0, 0, a.tool_length), -Eigen::Vector3d::UnitZ(), radial);
  }

  Pose3d to_base(const Pose3d& world_pose) const {
    return settings.arm.base.inverse(Eigen::Isometry) * world_pose;
  }

  /// World capsules of the arm at joints q from the DH model (used before the arm moves there).
  std::vector<LinkSegment> fk_segments(const Joints& q) const {
    const auto f = kin.frames(q);
    const DhTable& dh = kin.settings.dh;
    const Ur5Settings& a = settings.arm;
    std::vector<LinkSegment> out;
    const Eigen::Vector3d o = Eigen::Vector3d::Zero();
    const double radii[6] = {0.060, 0.054, 0.045, 0.040, 0.040, 0.0375};
    for (int k = 0; k < 6; ++k) {
      const Pose3d jk = a.base * f[k] * Eigen::AngleAxisd(q[k], Eigen::Vector3d::UnitZ());
      const Eigen::Vector3d end(dh.a[k], 0, dh.d[k]);
      out.push_back({jk * o, jk * end, radii[k]});
    }
    const Pose3d fl = a.base * f[6];
    out.push_back({fl.translation(), fl * Eigen::Vector3d(0, 0, a.tool_length), a.tool_width * 0.7072});
    return out;
  }

  bool segments_in_view(const std::vector<LinkSegment>& segs) const {
    for (const LinkSegment& s : segs) {
      for (int t = 0; t <= 10; ++t) {
        const Eigen::Vector3d p = s.p0 + (s.p1 - s.p0) * (t / 10.0);
        if (point_in_view(settings.camera, p, s.radius)) return true;
      }
    }
    return false;
  }

  /// Height of the elbow (DH frame 3 origin) in the world: higher is safer over the heap.
  double elbow_height(const Joints& q) const { return (settings.arm.base * kin.frames(q)[2]).translation().z(); }

  /// The IK solution for the tool-down tip nearest to `seed` within the joint limits.
  IkResult ik_tip(const Eigen::Vector3d& tip, const Joints& seed) const {
    return kin.inverse(to_base(flange_for_tip(tip)), seed);
  }

  /// Home: the IK solution for Ur5Settings::home_tip with the whole arm out of the camera's
  /// view, elbow highest.
  Joints choose_home() const {
    const Pose3d target = to_base(flange_for_tip(settings.arm.home_tip));
    const std::vector<Joints> sols = kin.inverse_all(target, 0.0);
    CLUTTEREST_CHECK(!sols.empty(), "Ur5Settings::home_tip " + fmt(settings.arm.home_tip) + " is out of reach");
    double best = -std::numeric_limits<double>::infinity();
    Joints home_q = sols.front();
    bool found = false;
    for (const Joints& q : sols) {
      if (!kin.within_limits(q) || segments_in_view(fk_segments(q))) continue;
      const double score = elbow_height(q);
      if (score > best) {
        best = score;
        home_q = q;
        found = true;
      }
    }
    CLUTTEREST_CHECK(found, "Ur5Settings::home_tip " + fmt(settings.arm.home_tip) +
                                ": every arm configuration there is inside the camera's view");
    return home_q;
  }

  Eigen::Vector3d tip_world() const { return arm->tool_tip().translation(); }

  // ---- motion --------------------------------------------------------------------------------
  struct MotionResult {
    bool ok = true;
    bool contact = false;   // the tool touched an object (only when monitored)
    int contact_object = -1;
    std::string message;
  };

  /// The object the tool (last link) touches, or -1.
  int tool_contact() const {
    const btCollisionObject* tool = arm->tool_collider();
    const int n = dispatcher->getNumManifolds();
    for (int m = 0; m < n; ++m) {
      const btPersistentManifold* man = dispatcher->getManifoldByIndexInternal(m);
      const btCollisionObject* a = man->getBody0();
      const btCollisionObject* b = man->getBody1();
      const btCollisionObject* other = a == tool ? b : (b == tool ? a : nullptr);
      if (!other || other == table.get() || other->getUserIndex() < 0 || arm->owns(other)) continue;
      for (int c = 0; c < man->getNumContacts(); ++c) {
        if (man->getContactPoint(c).getDistance() < 0.0005f) return other->getUserIndex();
      }
    }
    return -1;
  }

  void record_tip() {
    if (step_count % 4 == 0) last.tip_trajectory.push_back(tip_world().cast<float>());
  }

  void arm_step() {
    step();
    ++last.steps;
    record_tip();
  }

  /// Waits for the motors to reach the current target; checks the tip error against `tip`.
  MotionResult converge(const Eigen::Vector3d& tip, const char* what) {
    const Ur5Settings& a = settings.arm;
    MotionResult r;
    for (int s = 0; s < a.max_settle_steps; ++s) {
      const double err = (tip_world() - tip).norm();
      if (err < a.position_tolerance && arm->velocities().cwiseAbs().maxCoeff() < 0.05) return r;
      arm_step();
    }
    const double err = (tip_world() - tip).norm();
    if (err > a.max_tracking_error) {
      r.ok = false;
      r.message = std::string(what) + ": tool tip " + metres(err) + " from its target " + fmt(tip);
    }
    return r;
  }

  /// Joint-space move to q1 (smooth profile, fastest joint at joint_speed on average).
  MotionResult joint_move(const Joints& q1, const Eigen::Vector3d& tip1, const char* what) {
    const Ur5Settings& a = settings.arm;
    const double dt = settings.physics.time_step;
    const Joints q0 = arm->target();
    const double duration = std::max(0.25, (q1 - q0).cwiseAbs().maxCoeff() / a.joint_speed);
    const int n = std::max(1, static_cast<int>(std::ceil(duration / dt)));
    Joints prev = q0;
    for (int s = 1; s <= n; ++s) {
      const Joints q = q0 + smoothstep(static_cast<double>(s) / n) * (q1 - q0);
      arm->set_targets(q, (q - prev) / dt);
      prev = q;
      arm_step();
    }
    arm->set_targets(q1, Joints::Zero());
    return converge(tip1, what);
  }

  /// Straight-line tool-down tip motion p0 -> p1 at `speed`, IK at every step (nearest to the
  /// previous target). `monitor_above`: stop when the tool touches an object while the tip is
  /// higher than this (descent onto an object).
  MotionResult cartesian_move(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double speed,
                              const char* what, double monitor_above = std::numeric_limits<double>::infinity()) {
    const double dt = settings.physics.time_step;
    MotionResult r;
    const double length = (p1 - p0).norm();
    // Smoothstep peaks at 1.5x its mean speed: stretch the duration accordingly.
    const int n = std::max(1, static_cast<int>(std::ceil(1.5 * length / speed / dt)));
    Joints prev = arm->target();
    for (int s = 1; s <= n; ++s) {
      const Eigen::Vector3d p = p0 + smoothstep(static_cast<double>(s) / n) * (p1 - p0);
      const IkResult ik = ik_tip(p, prev);
      if (!ik.ok) {
        r.ok = false;
        r.message = std::string(what) + ": no IK at " + fmt(p) + " (" + ik.message + ")";
        arm->set_targets(prev, Joints::Zero());
        return r;
      }
      if ((ik.q - prev).cwiseAbs().maxCoeff() > kMaxJointStep) {
        r.ok = false;
        r.message = std::string(what) + ": IK jumps at " + fmt(p) + " (singularity or joint limit)";
        arm->set_targets(prev, Joints::Zero());
        return r;
      }
      arm->set_targets(ik.q, (ik.q - prev) / dt);
      prev = ik.q;
      arm_step();
      if (tip_world().z() > monitor_above) {
        const int hit = tool_contact();
        if (hit >= 0) {
          // Stop where we are.
          arm->set_targets(arm->joints(), Joints::Zero());
          r.contact = true;
          r.contact_object = hit;
          r.message = std::string(what) + ": tool touched object " + std::to_string(hit) + " at " + fmt(tip_world());
          return r;
        }
      }
    }
    arm->set_targets(prev, Joints::Zero());
    MotionResult c = converge(p1, what);
    return c;
  }

  bool move_home() {
    if (!arm) return true;
    const Eigen::Vector3d home_tip = settings.arm.home_tip;
    const Eigen::Vector3d tip = tip_world();
    // First straight up to the travel height when low over the table.
    const double travel = std::max(settings.arm.approach_height, top_all() + settings.arm.approach_clearance);
    if (tip.z() < travel - 0.01 && std::abs(tip.x()) < 0.6 && std::abs(tip.y()) < 0.6) {
      cartesian_move(tip, Eigen::Vector3d(tip.x(), tip.y(), travel), settings.arm.travel_speed, "lift");
    }
    return joint_move(home, home_tip, "move home").ok;
  }

  struct PathPlan {
    bool ok = false;
    Joints above = Joints::Zero();  // joints at path[0], the branch the whole path follows
    std::string message;
  };

  /// Finds an IK branch that follows the whole tool-down path continuously (no motion):
  /// candidates are all analytic solutions at path[0] (elbow up first, then nearest to `from`);
  /// each is chained along the path (nearest solution to the previous waypoint) and rejected
  /// when a waypoint has no solution or a joint jumps (a branch switch or a wrap at a limit).
  PathPlan plan(const std::vector<Eigen::Vector3d>& path, const Joints& from) const {
    PathPlan res;
    const Pose3d target = to_base(flange_for_tip(path.front()));
    const std::vector<Joints> sols = kin.inverse_all(target, from[5]);
    if (sols.empty()) {
      res.message = "waypoint " + fmt(path.front()) + ": pose out of reach (no analytic solution)";
      return res;
    }
    const double wrist_z = path.front().z() + settings.arm.tool_length;
    std::vector<std::pair<double, Joints>> candidates;
    for (const Joints& s : sols) {
      const IkResult r = kin.inverse(kin.forward(s), s);  // s itself, shifted into the limits
      if (!r.ok) continue;
      Joints q = r.q;
      // The 2 pi-equivalent nearest to `from` within the limits.
      for (int i = 0; i < 6; ++i) {
        double best = std::numeric_limits<double>::infinity();
        for (int k = -2; k <= 2; ++k) {
          const double v = r.q[i] + k * 2 * kPi;
          if (v < kin.settings.lower[i] || v > kin.settings.upper[i]) continue;
          if (std::abs(v - from[i]) < best) {
            best = std::abs(v - from[i]);
            q[i] = v;
          }
        }
      }
      const bool up = elbow_height(q) > wrist_z + 0.05;
      candidates.emplace_back((q - from).squaredNorm() + (up ? 0.0 : 1e3), q);
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    res.message = "waypoint " + fmt(path.front()) + ": all solutions violate the joint limits";
    for (const auto& c : candidates) {
      const std::string problem = chain_problem(path, c.second);
      if (problem.empty()) {
        res.ok = true;
        res.above = c.second;
        res.message.clear();
        return res;
      }
      res.message = problem;
    }
    return res;
  }

  /// Follows the path from the joints `seed` (at or near path[0]) by nearest IK solutions; returns
  /// "" or the first waypoint without a solution or with a joint jump.
  std::string chain_problem(const std::vector<Eigen::Vector3d>& path, const Joints& seed0) const {
    Joints seed = seed0;
    for (std::size_t i = 0; i < path.size(); ++i) {
      const IkResult r = ik_tip(path[i], seed);
      if (!r.ok) return "waypoint " + fmt(path[i]) + ": " + r.message;
      if ((r.q - seed).cwiseAbs().maxCoeff() > kMaxJointJump) {
        return "the path crosses a singularity or a joint limit near " + fmt(path[i]);
      }
      seed = r.q;
    }
    return "";
  }

  /// Largest joint change between path waypoints <= 2 cm apart (rad) before the plan is refused.
  static constexpr double kMaxJointJump = 0.35;
  /// Largest joint change of the IK target in one simulation step (rad).
  static constexpr double kMaxJointStep = 0.1;

  static std::vector<Eigen::Vector3d> densify(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double spacing) {
    std::vector<Eigen::Vector3d> out;
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int i = 0; i <= n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
    return out;
  }

  PushOutcome execute(const Push& push) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    check_push(push);
    last = PushRecord{};
    last.requested = push;
    PushOutcome& out = last.outcome;
    auto finish = [&](PushStatus status, std::string message) -> PushOutcome {
      out.status = status;
      out.message = std::move(message);
      last.wall_seconds = seconds_since(t0);
      last.cpu_seconds = cpu_seconds_since(c0);
      if (status == PushStatus::executed) ++executed;
      return out;
    };
    if (!arm) return finish(PushStatus::rejected, "the world has no arm");
    const Ur5Settings& a = settings.arm;
    const float h = settings.workspace_half;
    if (std::abs(push.start.x()) > h || std::abs(push.start.y()) > h) {
      return finish(PushStatus::rejected, "push start (" + std::to_string(push.start.x()) + ", " +
                                              std::to_string(push.start.y()) + ") is outside the workspace");
    }
    const int off_before = count_off();
    const double height = std::clamp(static_cast<double>(push.start.z()), a.min_push_height, a.max_push_height);
    const double travel = std::max(a.approach_height, top_all() + a.approach_clearance);
    const Eigen::Vector3d dir = push.direction.cast<double>();
    Eigen::Vector3d start(push.start.x(), push.start.y(), height);
    // Tip waypoints from `from` down to the sweep start s, along the sweep, and up again.
    auto tail_for = [&](const Eigen::Vector3d& from_pt, const Eigen::Vector3d& s) {
      const Eigen::Vector3d e = s + push.distance * dir;
      std::vector<Eigen::Vector3d> path = densify(from_pt, s, 0.02);
      for (const auto& p : densify(s, e, 0.01)) path.push_back(p);
      for (const auto& p : densify(e, Eigen::Vector3d(e.x(), e.y(), travel), 0.02)) path.push_back(p);
      return path;
    };
    const PathPlan first = plan(tail_for(Eigen::Vector3d(start.x(), start.y(), travel), start), arm->target());
    if (!first.ok) return finish(PushStatus::unreachable, "push not reachable: " + first.message);

    // 1. Above the start, in joint space, on the IK branch that follows the whole path.
    const Eigen::Vector3d above(start.x(), start.y(), travel);
    MotionResult m = joint_move(first.above, above, "move above the start");
    if (!m.ok) {
      move_home();
      return finish(PushStatus::failed, m.message);
    }
    // 2. Descend to the push height. When the tool lands on an object (contact above the push
    //    height), rise a little, step back against the push direction and descend again, up to
    //    max_backoff behind the requested start.
    Eigen::Vector3d from = above;
    bool down = false;
    std::string why;
    double back = 0.0;
    for (;;) {
      m = cartesian_move(from, start, a.travel_speed, "descent", height + 0.005);
      if (!m.contact) {
        if (!m.ok) {
          move_home();
          return finish(PushStatus::failed, m.message);
        }
        down = true;
        break;
      }
      why = m.message;
      back += a.backoff_step;
      if (back > a.max_backoff + 1e-9) break;
      const Eigen::Vector3d tip = tip_world();
      const Eigen::Vector3d up(tip.x(), tip.y(), std::min(travel, tip.z() + a.backoff_lift));
      const Eigen::Vector3d next = start - a.backoff_step * dir;
      const Eigen::Vector3d next_up(next.x(), next.y(), up.z());
      std::vector<Eigen::Vector3d> rest = densify(tip, up, 0.02);
      for (const auto& p : densify(up, next_up, 0.01)) rest.push_back(p);
      for (const auto& p : tail_for(next_up, next)) rest.push_back(p);
      const std::string problem = chain_problem(rest, arm->target());
      if (!problem.empty()) {
        why += "; backing off: " + problem;
        break;
      }
      cartesian_move(tip, up, a.travel_speed, "retreat");
      cartesian_move(up, next_up, a.travel_speed, "back off");
      ++last.backoffs;
      start = next;
      from = next_up;
    }
    if (!down) {
      move_home();
      settle(a.settle_after_push_steps);
      out.objects_off_table = count_off() - off_before;
      return finish(PushStatus::collision, "descent blocked within " + metres(a.max_backoff) +
                                               " behind the start: " + why);
    }
    last.start = start.cast<float>();
    // 3. Sweep along the push direction (the paper's Sec. III-D: parallel to the table).
    const Eigen::Vector3d end = start + push.distance * dir;
    last.end = end.cast<float>();
    MotionResult sweep = cartesian_move(start, end, a.tool_speed, "sweep");
    // 4. Up and away, home.
    cartesian_move(tip_world(), Eigen::Vector3d(tip_world().x(), tip_world().y(), travel), a.travel_speed, "lift");
    const bool home_ok = joint_move(home, a.home_tip, "move home").ok;
    settle(a.settle_after_push_steps);
    remove_outside();
    out.objects_off_table = count_off() - off_before;
    if (!sweep.ok) return finish(PushStatus::failed, sweep.message);
    if (!home_ok) return finish(PushStatus::failed, "the arm did not return home");
    std::string msg;
    if (last.backoffs > 0) {
      msg = "started " + metres(last.backoffs * a.backoff_step) + " behind the requested start";
    }
    return finish(PushStatus::executed, msg);
  }

  int count_off() const {
    int n = 0;
    for (const Object& o : objects) n += o.off_table ? 1 : 0;
    return n;
  }

  bool arm_in_view() const { return arm && segments_in_view(arm->world_segments()); }

  // ---- camera --------------------------------------------------------------------------------
  Observation observe() {
    if (arm && arm_in_view()) move_home();
    std::vector<TriangleMesh> meshes;
    std::vector<Rgb> colors;
    std::vector<std::uint16_t> ids;  // mesh k -> mask id (object index + 1)
    for (std::size_t i = 0; i < objects.size(); ++i) {
      if (objects[i].off_table) continue;
      meshes.push_back(transformed(objects[i].model.mesh, object_pose(static_cast<int>(i))));
      colors.push_back(instance_color(i));  // by object index: stable across frames
      ids.push_back(static_cast<std::uint16_t>(i + 1));
    }
    RenderSettings rs;
    rs.render_table = true;  // the table top (id 0, depth = camera height)
    rs.table_half_extent = settings.workspace_half;
    RenderedFrame frame = render(settings.camera, meshes, colors, rs);
    Observation obs;
    obs.camera = settings.camera;
    obs.depth = std::move(frame.depth);
    obs.color = std::move(frame.color);
    obs.mask = std::move(frame.mask);
    for (auto& m : obs.mask.data) {
      if (m > 0) m = ids[m - 1u];
    }
    if (settings.depth_noise > 0.0f) add_depth_noise(obs.depth, settings.depth_noise, derive_seed(settings.noise_seed, frames));
    ++frames;
    return obs;
  }
};

// ---- public API ------------------------------------------------------------------------------

BulletWorld::BulletWorld() : BulletWorld(Settings{}) {}
BulletWorld::BulletWorld(Settings settings) : impl_(std::make_unique<Impl>(std::move(settings))) {}
BulletWorld::~BulletWorld() = default;
BulletWorld::BulletWorld(BulletWorld&&) noexcept = default;
BulletWorld& BulletWorld::operator=(BulletWorld&&) noexcept = default;

void BulletWorld::clear() {
  impl_->destroy();
  impl_->build();
}

int BulletWorld::add_object(const ObjectModel& model, const Pose& pose) { return impl_->add_object(model, pose); }

SettleReport BulletWorld::settle(int max_steps) {
  CLUTTEREST_CHECK(max_steps >= 0, "BulletWorld::settle: max_steps must be >= 0");
  SettleReport r = impl_->settle(max_steps);
  impl_->remove_outside();
  return r;
}

ClutterSettings ClutterSettings::for_difficulty(const std::string& name) {
  if (name == "easy") return easy();
  if (name == "normal") return normal();
  if (name == "hard") return hard();
  if (name == "challenging") return challenging();
  if (name == "sparse") return sparse();
  throw Error("unknown difficulty '" + name + "' (expected easy, normal, hard, challenging or sparse)");
}

SceneReport BulletWorld::generate(const std::vector<ObjectModel>& models, const ClutterSettings& clutter,
                                  std::uint64_t seed) {
  CLUTTEREST_CHECK(!models.empty(), "BulletWorld::generate: the object list is empty");
  CLUTTEREST_CHECK(clutter.num_objects > 0 && clutter.num_objects <= 200,
                   "ClutterSettings::num_objects must be in [1, 200], got " + std::to_string(clutter.num_objects));
  CLUTTEREST_CHECK(clutter.region > 0 && clutter.region <= 2.0 * impl_->settings.workspace_half,
                   "ClutterSettings::region must be in (0, workspace], got " + std::to_string(clutter.region));
  CLUTTEREST_CHECK(clutter.drop_gap >= 0 && clutter.max_steps_per_drop >= 0 && clutter.max_final_steps >= 0,
                   "ClutterSettings: drop_gap and step limits must be >= 0");
  CLUTTEREST_CHECK(clutter.mode != DropMode::bin ||
                       (clutter.drop_height > 0 && clutter.drop_height < 2.0 && clutter.wall_height > 0 &&
                        clutter.wall_thickness > 0 && clutter.wall_lowering_speed >= 0 &&
                        std::isfinite(clutter.wall_lowering_speed)),
                   "ClutterSettings: bin drops need drop_height in (0, 2) m, positive wall sizes and a "
                   "wall_lowering_speed >= 0");
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  clear();
  SceneReport rep;
  Rng rng(seed);
  // Model choice: shuffled passes over the list (every model once before any repeats).
  std::vector<int> bag;
  while (static_cast<int>(rep.model_indices.size()) < clutter.num_objects) {
    if (bag.empty()) {
      for (int i = 0; i < static_cast<int>(models.size()); ++i) bag.push_back(i);
      for (std::size_t i = bag.size(); i > 1; --i) std::swap(bag[i - 1], bag[rng.below(i)]);
    }
    rep.model_indices.push_back(bag.back());
    bag.pop_back();
  }
  const bool bin = clutter.mode == DropMode::bin;
  if (bin) impl_->add_walls(clutter.region, clutter.wall_height, clutter.wall_thickness);
  const double half = 0.5 * clutter.region;
  for (int k = 0; k < clutter.num_objects; ++k) {
    const ObjectModel& m = models[static_cast<std::size_t>(rep.model_indices[static_cast<std::size_t>(k)])];
    // Uniform random orientation (normalised 4D Gaussian), uniform position over the region.
    Eigen::Quaternionf q(static_cast<float>(rng.normal()), static_cast<float>(rng.normal()),
                         static_cast<float>(rng.normal()), static_cast<float>(rng.normal()));
    q.normalize();
    const Cloud rotated = q.toRotationMatrix() * m.mesh.vertices;
    const Vec3 lo = rotated.rowwise().minCoeff(), hi = rotated.rowwise().maxCoeff();
    float x = 0.0f, y = 0.0f;
    if (bin) {  // the whole object starts inside the walls (centred when it is wider than the bin)
      const double hx = std::max(0.0, half - 0.5 * static_cast<double>(hi.x() - lo.x()));
      const double hy = std::max(0.0, half - 0.5 * static_cast<double>(hi.y() - lo.y()));
      x = static_cast<float>(rng.uniform(-hx, hx)) - 0.5f * (hi.x() + lo.x());
      y = static_cast<float>(rng.uniform(-hy, hy)) - 0.5f * (hi.y() + lo.y());
    } else {
      x = static_cast<float>(rng.uniform(-half, half));
      y = static_cast<float>(rng.uniform(-half, half));
    }
    const float below = impl_->top_over(Eigen::Vector2f(x + lo.x(), y + lo.y()), Eigen::Vector2f(x + hi.x(), y + hi.y()));
    float z = below - lo.z() + static_cast<float>(clutter.drop_gap);
    if (bin) z = std::max(z, static_cast<float>(clutter.drop_height));
    Pose p = Pose::Identity();
    p.linear() = q.toRotationMatrix();
    p.translation() = Vec3(x, y, z);
    impl_->add_object(m, p);
    const SettleReport s = impl_->settle(clutter.max_steps_per_drop);
    rep.steps += s.steps;
    rep.drops_unsettled += s.settled ? 0 : 1;
  }
  if (bin) {
    const SettleReport in_bin = impl_->settle(clutter.max_final_steps);
    rep.steps += in_bin.steps;
    if (clutter.wall_lowering_speed > 0)
      rep.steps += impl_->lower_walls(clutter.wall_lowering_speed, clutter.wall_height);
    else
      impl_->remove_walls();
  }
  const SettleReport fin = impl_->settle(clutter.max_final_steps);
  rep.steps += fin.steps;
  rep.settled = fin.settled;
  impl_->remove_outside();
  rep.objects_off_table = impl_->count_off();
  if (!rep.settled) {
    rep.message = "the heap did not come to rest within " + std::to_string(clutter.max_final_steps) + " steps";
  }
  rep.wall_seconds = seconds_since(t0);
  rep.cpu_seconds = cpu_seconds_since(c0);
  return rep;
}

Observation BulletWorld::observe() { return impl_->observe(); }
PushOutcome BulletWorld::execute(const Push& push) { return impl_->execute(push); }

int BulletWorld::num_objects() const { return static_cast<int>(impl_->objects.size()); }

const ObjectModel& BulletWorld::model(int i) const {
  CLUTTEREST_CHECK(i >= 0 && i < num_objects(), "BulletWorld::model: index " + std::to_string(i) + " out of range");
  return impl_->objects[static_cast<std::size_t>(i)].model;
}

Pose BulletWorld::pose(int i) const {
  CLUTTEREST_CHECK(i >= 0 && i < num_objects(), "BulletWorld::pose: index " + std::to_string(i) + " out of range");
  return impl_->object_pose(i);
}

std::vector<Pose> BulletWorld::poses() const {
  std::vector<Pose> out;
  for (int i = 0; i < num_objects(); ++i) out.push_back(impl_->object_pose(i));
  return out;
}

TriangleMesh BulletWorld::world_mesh(int i) const { return transformed(model(i).mesh, pose(i)); }

std::vector<TriangleMesh> BulletWorld::world_meshes() const {
  std::vector<TriangleMesh> out;
  for (int i = 0; i < num_objects(); ++i) out.push_back(world_mesh(i));
  return out;
}

bool BulletWorld::off_table(int i) const {
  CLUTTEREST_CHECK(i >= 0 && i < num_objects(), "BulletWorld::off_table: index " + std::to_string(i) + " out of range");
  return impl_->objects[static_cast<std::size_t>(i)].off_table;
}

int BulletWorld::num_off_table() const { return impl_->count_off(); }

std::vector<int> BulletWorld::on_table() const {
  std::vector<int> out;
  for (int i = 0; i < num_objects(); ++i) {
    if (!impl_->objects[static_cast<std::size_t>(i)].off_table) out.push_back(i);
  }
  return out;
}

const PushRecord& BulletWorld::last_push() const { return impl_->last; }
int BulletWorld::pushes_executed() const { return impl_->executed; }

bool BulletWorld::has_arm() const { return impl_->arm != nullptr; }
const Ur5Kinematics& BulletWorld::kinematics() const { return impl_->kin; }

Joints BulletWorld::arm_joints() const {
  CLUTTEREST_CHECK(has_arm(), "BulletWorld: the world has no arm");
  return impl_->arm->joints();
}

Joints BulletWorld::home_joints() const { return impl_->home; }

Pose3d BulletWorld::flange_pose() const { return arm_frame(6); }

Pose3d BulletWorld::tool_tip_pose() const {
  CLUTTEREST_CHECK(has_arm(), "BulletWorld: the world has no arm");
  return impl_->arm->tool_tip();
}

Pose3d BulletWorld::arm_frame(int i) const {
  CLUTTEREST_CHECK(has_arm(), "BulletWorld: the world has no arm");
  return impl_->arm->frame(i);
}

void BulletWorld::teleport_arm(const Joints& q) {
  CLUTTEREST_CHECK(has_arm(), "BulletWorld: the world has no arm");
  CLUTTEREST_CHECK(q.allFinite() && impl_->kin.within_limits(q), "BulletWorld::teleport_arm: joints outside the limits");
  impl_->arm->teleport(q);
}

bool BulletWorld::move_home() { return impl_->move_home(); }
bool BulletWorld::arm_in_view() const { return impl_->arm_in_view(); }

void BulletWorld::step(int n) {
  CLUTTEREST_CHECK(n >= 0, "BulletWorld::step: n must be >= 0");
  for (int i = 0; i < n; ++i) impl_->step();
}

double BulletWorld::time() const { return static_cast<double>(impl_->step_count) * impl_->settings.physics.time_step; }
long long BulletWorld::steps() const { return impl_->step_count; }
const BulletWorld::Settings& BulletWorld::settings() const { return impl_->settings; }

}  // namespace clutterest::bullet
