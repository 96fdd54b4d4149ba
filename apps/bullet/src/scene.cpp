// BulletWorld: world lifetime, table, bin walls, settling and clutter generation.

#include <algorithm>
#include <cmath>
#include <mutex>
#include <utility>

#include "clutterest/core/random.hpp"
#include "clutterest/objects/primitives.hpp"
#include "world_impl.hpp"

namespace clutterest::bullet {

using namespace detail;

namespace {

// Bullet's deactivation time is a process-wide global. Worlds may be built on several threads
// (one world per thread is fine): write it under a lock and only when it changes, so worlds
// that share the setting never race on it.
void set_deactivation_time(double seconds) {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  if (gDeactivationTime != btScalar(seconds)) gDeactivationTime = btScalar(seconds);
}

}  // namespace

void BulletWorld::Impl::build() {
  const auto& ph = settings.physics;
  config = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher = std::make_unique<btCollisionDispatcher>(config.get());
  broadphase = std::make_unique<btDbvtBroadphase>();
  solver = std::make_unique<btMultiBodyConstraintSolver>();
  world = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher.get(), broadphase.get(), solver.get(), config.get());
  set_deactivation_time(ph.deactivation_time);
  world->setGravity(btVector3(0, 0, btScalar(-ph.gravity)));
  world->getSolverInfo().m_numIterations = ph.solver_iterations;
  world->getSolverInfo().m_splitImpulse = 1;
  world->setSynchronizeAllMotionStates(false);
  // Frozen objects never move (walls move only while kinematic, hence active): skip their boxes.
  // Not with islands alone, whose trajectories depend on it (the scenes before 2026-12-24).
  world->setForceUpdateAllAabbs(!ph.freeze_at_rest);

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
  scene_seed = 0;
  last = PushRecord{};
  executed = 0;
}

/// Static walls around the square |x|, |y| <= side / 2 (inner faces there); bit k of `sides`
/// keeps wall k (+x, -x, +y, -y).
void BulletWorld::Impl::add_walls(double side, double height, double thickness, unsigned sides) {
  remove_walls();
  const auto& ph = settings.physics;
  const double h = 0.5 * side, t = 0.5 * thickness;
  const double cx[4] = {h + t, -(h + t), 0.0, 0.0}, cy[4] = {0.0, 0.0, h + t, -(h + t)};
  for (int k = 0; k < 4; ++k) {
    if (!(sides & (1u << k))) continue;
    const double ex = k < 2 ? t : h + 2 * t, ey = k < 2 ? h + 2 * t : t;
    wall_meshes.push_back(
        make_box(Vec3(static_cast<float>(2 * ex), static_cast<float>(2 * ey), static_cast<float>(height))));
    wall_meshes.back().vertices.colwise() +=
        Vec3(static_cast<float>(cx[k]), static_cast<float>(cy[k]), static_cast<float>(0.5 * height));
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

/// Removes the bin walls and wakes every object so the heap can slump outwards (frozen ones only
/// where they touch a wall; the rest thaw as the slump reaches them).
void BulletWorld::Impl::remove_walls() {
  thaw_touching_walls();
  for (auto& w : walls) world->removeRigidBody(w.get());
  walls.clear();
  wall_shapes.clear();
  wall_meshes.clear();
  for (Object& o : objects) {
    if (!o.off_table && !o.frozen) o.body->activate(true);
  }
}

/// Lowers the bin walls into the table at `speed` (m/s), starting level with the top of the
/// heap, then removes them: the heap spreads as the walls sink instead of collapsing at once.
/// Returns the simulation steps taken.
int BulletWorld::Impl::lower_walls(double speed, double height) {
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
    if (!o.off_table && !o.frozen) o.body->activate(true);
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

void BulletWorld::Impl::destroy() {
  for (auto& w : walls) world->removeRigidBody(w.get());
  walls.clear();
  wall_shapes.clear();
  wall_meshes.clear();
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

void BulletWorld::Impl::step() {
  world->stepSimulation(btScalar(settings.physics.time_step), 0, btScalar(settings.physics.time_step));
  ++step_count;
  remove_fallen();
  if (!settings.physics.freeze_at_rest) return;
  wake_touched();
  if (step_count % settings.physics.rest_steps == 0) freeze_resting();
}

void BulletWorld::Impl::freeze(Object& o) {
  if (o.frozen || o.off_table) return;
  o.body->setLinearVelocity(btVector3(0, 0, 0));
  o.body->setAngularVelocity(btVector3(0, 0, 0));
  o.body->setMassProps(0, btVector3(0, 0, 0));  // sets CF_STATIC_OBJECT: no island, no integration
  o.body->updateInertiaTensor();
  o.body->setActivationState(ISLAND_SLEEPING);
  o.frozen = true;
}

void BulletWorld::Impl::thaw(Object& o) {
  if (!o.frozen) return;
  o.frozen = false;
  o.rest_windows = 0;
  if (o.off_table) return;
  o.body->setMassProps(btScalar(o.model.mass), o.inertia);
  o.body->updateInertiaTensor();
  o.body->setGravity(world->getGravity());
  o.body->activate(true);
}

void BulletWorld::Impl::thaw_all() {
  for (Object& o : objects) thaw(o);
}

/// The object whose body `c` is, or nullptr (the table, a wall, an arm link).
BulletWorld::Impl::Object* BulletWorld::Impl::object_of(const btCollisionObject* c) {
  const int i = c->getUserIndex();
  if (i < 0 || i >= static_cast<int>(objects.size())) return nullptr;
  Object& o = objects[static_cast<std::size_t>(i)];
  return o.body.get() == c ? &o : nullptr;
}

/// Thaws the frozen objects that touch a bin wall, before the walls go.
void BulletWorld::Impl::thaw_touching_walls() {
  const int n = dispatcher->getNumManifolds();
  for (int m = 0; m < n; ++m) {
    const btPersistentManifold* man = dispatcher->getManifoldByIndexInternal(m);
    const btCollisionObject* a = man->getBody0();
    const btCollisionObject* b = man->getBody1();
    for (const auto& w : walls) {
      const btCollisionObject* other = a == w.get() ? b : (b == w.get() ? a : nullptr);
      if (Object* o = other ? object_of(other) : nullptr) thaw(*o);
    }
  }
}

void BulletWorld::Impl::wake_touched() {
  const auto& ph = settings.physics;
  const btScalar v2 = btScalar(ph.wake_linear * ph.wake_linear), w2 = btScalar(ph.wake_angular * ph.wake_angular);
  auto frozen_object = [&](const btCollisionObject* c) -> Object* {
    Object* o = object_of(c);
    return o && o->frozen ? o : nullptr;
  };
  auto wakes = [&](const btCollisionObject* c) {
    if (c->isKinematicObject() || (arm && arm->owns(c))) return true;  // sinking walls, the arm
    const Object* o = object_of(c);
    if (!o || o->frozen || o->off_table) return false;
    return o->body->getLinearVelocity().length2() > v2 || o->body->getAngularVelocity().length2() > w2;
  };
  const int n = dispatcher->getNumManifolds();
  for (int m = 0; m < n; ++m) {
    const btPersistentManifold* man = dispatcher->getManifoldByIndexInternal(m);
    const btCollisionObject* a = man->getBody0();
    const btCollisionObject* b = man->getBody1();
    Object* fa = frozen_object(a);
    Object* fb = frozen_object(b);
    if (!fa && !fb) continue;
    bool touching = false;
    for (int c = 0; c < man->getNumContacts() && !touching; ++c)
      touching = man->getContactPoint(c).getDistance() < btScalar(0.001);
    if (!touching) continue;
    if (fa && wakes(b)) thaw(*fa);
    if (fb && wakes(a)) thaw(*fb);
  }
}

std::vector<btTransform> BulletWorld::Impl::snapshot() const {
  std::vector<btTransform> t;
  for (const Object& o : objects) t.push_back(o.body->getWorldTransform());
  return t;
}

/// At rest over a window: every awake object moved less than sleep_linear * window and turned
/// less than sleep_angular * window since `before` (net motion, so contact jitter of compound
/// shapes does not keep a heap "moving" forever).
bool BulletWorld::Impl::at_rest_since(const std::vector<btTransform>& before, double window) const {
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

/// Every rest_steps steps (PhysicsSettings::freeze_at_rest): an object at rest over two windows
/// in a row, measured from the first one's start, is frozen (one window can catch a rolling
/// object at the turning point of its swing, and window by window a slow slide adds up). First,
/// the frozen objects in contact with one that moved over the window thaw: a support that creeps
/// away slower than wake_linear would otherwise leave what lay on it hanging.
void BulletWorld::Impl::freeze_resting() {
  const auto& ph = settings.physics;
  const double window = ph.rest_steps * ph.time_step;
  const btScalar max_move = btScalar(ph.sleep_linear * window), max_turn = btScalar(ph.sleep_angular * window);
  std::vector<char> moved(objects.size(), 0);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    Object& o = objects[i];
    if (o.frozen || o.off_table) continue;
    const btTransform& now = o.body->getWorldTransform();
    const btQuaternion dq = o.rest_from.getRotation().inverse() * now.getRotation();
    const bool still = o.rest_windows > 0 && (now.getOrigin() - o.rest_from.getOrigin()).length() <= max_move &&
                       dq.getAngleShortestPath() <= max_turn;
    if (still) {
      ++o.rest_windows;
    } else {
      moved[i] = o.rest_windows > 0;  // the first window only starts the count
      o.rest_from = now;
      o.rest_windows = 1;
    }
  }
  const int n = dispatcher->getNumManifolds();
  for (int m = 0; m < n; ++m) {
    const btPersistentManifold* man = dispatcher->getManifoldByIndexInternal(m);
    if (man->getNumContacts() == 0) continue;
    Object* a = object_of(man->getBody0());
    Object* b = object_of(man->getBody1());
    if (!a || !b) continue;
    if (a->frozen && moved[static_cast<std::size_t>(b - objects.data())]) thaw(*a);
    if (b->frozen && moved[static_cast<std::size_t>(a - objects.data())]) thaw(*b);
  }
  for (Object& o : objects)
    if (!o.frozen && !o.off_table && o.rest_windows > 2) freeze(o);
}

void BulletWorld::Impl::put_to_sleep() {
  for (Object& o : objects) {
    if (o.off_table || !o.body->isActive()) continue;
    if (settings.physics.freeze_at_rest) {
      freeze(o);
      continue;
    }
    o.body->setLinearVelocity(btVector3(0, 0, 0));
    o.body->setAngularVelocity(btVector3(0, 0, 0));
    o.body->setActivationState(ISLAND_SLEEPING);
  }
}

SettleReport BulletWorld::Impl::settle(int max_steps) {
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

// ---- public API: lifetime and scenes ------------------------------------------------------

void BulletWorld::clear() {
  impl_->destroy();
  impl_->build();
}

SettleReport BulletWorld::settle(int max_steps) {
  CLUTTEREST_CHECK(max_steps >= 0, "BulletWorld::settle: max_steps must be >= 0");
  SettleReport r = impl_->settle(max_steps);
  impl_->remove_outside();
  return r;
}

namespace {
struct NamedDifficulty {
  const char* name;
  ClutterSettings (*make)();
};
// The order is part of every seed (difficulties()).
constexpr NamedDifficulty kDifficulties[] = {
    {"easy", &ClutterSettings::easy},     {"normal", &ClutterSettings::normal},
    {"hard", &ClutterSettings::hard},     {"challenging", &ClutterSettings::challenging},
    {"sparse", &ClutterSettings::sparse}, {"corner", &ClutterSettings::corner},
};
}  // namespace

const std::vector<std::string>& ClutterSettings::difficulties() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& d : kDifficulties) v.emplace_back(d.name);
    return v;
  }();
  return names;
}

ClutterSettings ClutterSettings::for_difficulty(const std::string& name) {
  for (const auto& d : kDifficulties)
    if (name == d.name) return d.make();
  std::string known;
  for (const auto& d : kDifficulties) known += (known.empty() ? "" : ", ") + std::string(d.name);
  throw Error("unknown difficulty '" + name + "' (expected one of " + known + ")");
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
                        std::isfinite(clutter.wall_lowering_speed) && clutter.kept_walls <= 0xF &&
                        (clutter.kept_walls == 0 || (clutter.kept_wall_height > 0 && clutter.kept_wall_height < 2.0))),
                   "ClutterSettings: bin drops need drop_height in (0, 2) m, positive wall sizes, a "
                   "wall_lowering_speed >= 0, kept_walls a mask of the four sides (0-15) and, with kept walls, "
                   "kept_wall_height in (0, 2) m");
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = thread_cpu_seconds();
  clear();
  impl_->scene_seed = seed;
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
    const float below =
        impl_->top_over(Eigen::Vector2f(x + lo.x(), y + lo.y()), Eigen::Vector2f(x + hi.x(), y + hi.y()));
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
    // A corner heap: the kept walls come back at their lower height before the heap moves again.
    if (clutter.kept_walls != 0)
      impl_->add_walls(clutter.region, clutter.kept_wall_height, clutter.wall_thickness, clutter.kept_walls);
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
  rep.cpu_seconds = thread_cpu_seconds() - c0;
  return rep;
}

}  // namespace clutterest::bullet
