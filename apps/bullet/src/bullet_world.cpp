#include "clutterest_bullet/bullet_world.hpp"

#include <cmath>
#include <utility>

#include "world_impl.hpp"

namespace clutterest::bullet {

using namespace detail;

void BulletWorld::Impl::validate() const {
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
  settings.sensor.validate();
  const auto& a = settings.arm;
  CLUTTEREST_CHECK(a.tool_length > 0 && a.tool_width > 0 && a.tool_mass > 0,
                   "Ur5Settings: tool length, width and mass must be positive");
  CLUTTEREST_CHECK(a.tool_speed > 0 && a.travel_speed > 0 && a.joint_speed > 0, "Ur5Settings: speeds must be positive");
  CLUTTEREST_CHECK(a.min_push_height > 0 && a.max_push_height >= a.min_push_height,
                   "Ur5Settings: need 0 < min_push_height <= max_push_height");
  CLUTTEREST_CHECK(a.approach_height > a.max_push_height, "Ur5Settings: approach_height must exceed max_push_height");
  CLUTTEREST_CHECK(a.backoff_step > 0 && a.max_backoff >= 0, "Ur5Settings: backoff must be non-negative");
}

// ---- public API ------------------------------------------------------------------------------

BulletWorld::BulletWorld() : BulletWorld(Settings{}) {}
BulletWorld::BulletWorld(Settings settings) : impl_(std::make_unique<Impl>(std::move(settings))) {}
BulletWorld::~BulletWorld() = default;
BulletWorld::BulletWorld(BulletWorld&&) noexcept = default;
BulletWorld& BulletWorld::operator=(BulletWorld&&) noexcept = default;

int BulletWorld::add_object(const ObjectModel& model, const Pose& pose) { return impl_->add_object(model, pose); }

Observation BulletWorld::observe() { return impl_->observe(); }
std::uint64_t BulletWorld::frames_observed() const { return impl_->frames; }
void BulletWorld::rewind_frames(std::uint64_t k) {
  CLUTTEREST_CHECK(k <= impl_->frames, "BulletWorld::rewind_frames: frame " + std::to_string(k) + " is ahead of the " +
                                           std::to_string(impl_->frames) + " observed");
  impl_->frames = k;
}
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

Ur5ReachCheck BulletWorld::reach_check() const {
  CLUTTEREST_CHECK(impl_->arm != nullptr, "BulletWorld::reach_check: the world has no arm");
  Ur5ReachCheck c;
  c.reach = std::make_shared<const Ur5Reach>(impl_->reach);
  c.from = impl_->home;
  return c;
}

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
  CLUTTEREST_CHECK(q.allFinite() && impl_->kin.within_limits(q),
                   "BulletWorld::teleport_arm: joints outside the limits");
  impl_->arm->teleport(q);
}

bool BulletWorld::move_home() { return impl_->move_home(); }
bool BulletWorld::arm_in_view() const { return impl_->arm_in_view(); }

void BulletWorld::step(int n) {
  CLUTTEREST_CHECK(n >= 0, "BulletWorld::step: n must be >= 0");
  for (int i = 0; i < n; ++i) impl_->step();
}

int BulletWorld::num_frozen() const {
  int n = 0;
  for (const auto& o : impl_->objects) n += o.frozen && !o.off_table ? 1 : 0;
  return n;
}

void BulletWorld::wake_all() {
  impl_->thaw_all();
  for (auto& o : impl_->objects)
    if (!o.off_table) o.body->activate(true);
}

double BulletWorld::time() const { return static_cast<double>(impl_->step_count) * impl_->settings.physics.time_step; }
long long BulletWorld::steps() const { return impl_->step_count; }
const BulletWorld::Settings& BulletWorld::settings() const { return impl_->settings; }

}  // namespace clutterest::bullet
