#pragma once
// BulletWorld::Impl, shared by the adapter's translation units (private, not installed):
//   bullet_world.cpp  public API, settings validation
//   scene.cpp         world lifetime, table, bin walls, settling, clutter generation
//   objects.cpp       rigid bodies of the objects, off-table bookkeeping, heights
//   arm_geometry.cpp  arm capsules, view checks, home
//   ur5_reach.cpp     IK path planning (Ur5Reach, Bullet-free) and its push checker
//   arm_motion.cpp    motor-driven moves and the push
//   camera.cpp        observe()

#include <chrono>
#include <cstdint>
#include <ctime>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "clutterest/core/timing.hpp"
#include "clutterest_bullet/bullet_world.hpp"
#include "clutterest_bullet/ur5_reach.hpp"
#include "ur5_arm.hpp"

namespace clutterest::bullet {

namespace detail {

// Collision filter groups.
inline constexpr int kTableGroup = 1 << 6;
inline constexpr int kObjectGroup = 1 << 7;
inline constexpr int kArmGroup = 1 << 8;

using clutterest::seconds_since;       // core/timing.hpp
using clutterest::thread_cpu_seconds;  // a world runs on one thread

inline std::string metres(double v) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(3);
  s << v << " m";
  return s.str();
}

inline std::string fmt(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(3);
  s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

}  // namespace detail

struct BulletWorld::Impl {
  struct Object {
    ObjectModel model;
    std::vector<std::unique_ptr<btCollisionShape>> shapes;  // children first, root last
    std::unique_ptr<btRigidBody> body;
    bool off_table = false;
    Pose pose = Pose::Identity();                        // cached at removal
    Vec3 com = Vec3::Zero();                             // centre of mass in the object frame (the body's origin)
    btVector3 inertia{0, 0, 0};                          // local inertia, restored when a frozen body thaws
    bool frozen = false;                                 // static while at rest (PhysicsSettings::freeze_at_rest)
    int rest_windows = 0;                                // settling windows since rest_from, 0: none yet
    btTransform rest_from = btTransform::getIdentity();  // where its current rest began
  };

  struct MotionResult {
    bool ok = true;
    bool contact = false;  // the tool touched an object (only when monitored)
    int contact_object = -1;
    std::string message;
  };

  /// Largest joint change of the IK target in one simulation step (rad).
  static constexpr double kMaxJointStep = 0.1;

  Settings settings;
  Ur5Kinematics kin;
  Ur5Reach reach{settings.arm, kin};  // the arm's IK path planning (ur5_reach.hpp)
  Joints home = Joints::Zero();

  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<btBoxShape> table_shape;
  std::unique_ptr<btRigidBody> table;
  std::vector<std::unique_ptr<btBoxShape>> wall_shapes;  // bin walls (generate)
  std::vector<std::unique_ptr<btRigidBody>> walls;
  std::vector<TriangleMesh> wall_meshes;  // the walls in world coordinates, rendered as table (id 0)
  std::unique_ptr<Ur5Arm> arm;
  std::vector<Object> objects;

  PushRecord last;
  int executed = 0;
  long long step_count = 0;
  std::uint64_t frames = 0;      // observe() calls since build()
  std::uint64_t scene_seed = 0;  // the last generate() seed, 0 after build()

  explicit Impl(Settings s) : settings(std::move(s)) {
    validate();
    build();
  }
  ~Impl() { destroy(); }

  void validate() const;  // bullet_world.cpp

  // scene.cpp
  void build();
  /// Static walls around the square |x|, |y| <= side / 2; `sides` bit k: +x, -x, +y, -y.
  void add_walls(double side, double height, double thickness, unsigned sides = 0xF);
  void remove_walls();
  int lower_walls(double speed, double height);
  void destroy();
  void step();
  std::vector<btTransform> snapshot() const;
  bool at_rest_since(const std::vector<btTransform>& before, double window) const;
  void freeze_resting();
  void put_to_sleep();
  void freeze(Object& o);
  void thaw(Object& o);
  void thaw_all();
  void thaw_touching_walls();
  /// Thaws every frozen object in contact (within 1 mm) with a moving object, an arm link or a
  /// sinking wall.
  void wake_touched();
  Object* object_of(const btCollisionObject* c);
  SettleReport settle(int max_steps);

  // objects.cpp
  int add_object(const ObjectModel& model, const Pose& pose);
  Pose object_pose(int i) const;
  void mark_off(int i);
  int remove_fallen();
  int remove_outside();
  int count_off() const;
  float top_over(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi) const;
  float top_all() const;

  // arm_geometry.cpp
  std::vector<LinkSegment> fk_segments(const Joints& q) const;
  bool segments_in_view(const std::vector<LinkSegment>& segs) const;
  Joints choose_home() const;
  bool arm_in_view() const;
  Eigen::Vector3d tip_world() const { return arm->tool_tip().translation(); }

  // arm_motion.cpp
  int tool_contact() const;
  void record_tip();
  void arm_step();
  MotionResult converge(const Eigen::Vector3d& tip, const char* what);
  MotionResult joint_move(const Joints& q1, const Eigen::Vector3d& tip1, const char* what);
  MotionResult cartesian_move(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double speed, const char* what,
                              double monitor_above = std::numeric_limits<double>::infinity());
  bool move_home();
  PushOutcome execute(const Push& push);

  // camera.cpp
  Observation observe();
};

}  // namespace clutterest::bullet
