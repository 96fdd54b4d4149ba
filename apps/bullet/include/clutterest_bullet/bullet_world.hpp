#pragma once
// BulletWorld: the simulated table-top scene behind the World concept (explore/world.hpp).
//
// - A 1 m x 1 m table (top at z = 0) is the workspace x, y in [-0.5, 0.5].
// - Objects (the catalogue or any ObjectModel list) are Bullet rigid bodies with their real
//   collision shapes: one btConvexHullShape per convex part, a btCompoundShape for several parts.
// - Clutter as in the paper (Sec. IV): N random objects dropped one by one at random
//   orientations into temporary walls (a bin) that are then removed, so objects stack and lean;
//   "challenging" scenes use a narrower bin. Spread-out drops remain as `sparse`; `corner` keeps two
//   of the walls (lowered), so the heap stays piled against them: the dose-response's high level.
// - observe() renders the top-down RGB-D frame with the core rasteriser at the simulated poses.
// - execute(push) drives a simulated UR5 (btMultiBody with joint motors) through the push.
//
// Determinism: a fresh Bullet world per scene, single-threaded, fixed time step without
// interpolation substeps, seeded clutterest::Rng: the same seed gives bit-identical poses.
// This header does not include Bullet; programs need only Eigen and the core.
// Threads: one BulletWorld per thread is fine (each owns its Bullet world); a world is not
// thread-safe itself.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "clutterest/core/image.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/explore/world.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/interaction/push.hpp"
#include "clutterest/objects/object_model.hpp"
#include "clutterest/sensing/camera.hpp"
#include "clutterest/sensing/sensor_model.hpp"
#include "clutterest_bullet/ur5_kinematics.hpp"

namespace clutterest::bullet {

struct Ur5ReachCheck;  // ur5_reach.hpp

/// Rigid-body simulation parameters.
struct PhysicsSettings {
  double time_step = 1.0 / 240.0;  ///< seconds, fixed (one Bullet step per call, no substeps)
  int solver_iterations = 20;
  double gravity = 9.81;
  double friction = 0.6;            ///< object-object and object-table Coulomb friction
  double rolling_friction = 0.002;  ///< stops cans and fruit rolling forever
  double spinning_friction = 0.002;
  double restitution = 0.0;
  double linear_damping = 0.05;
  double angular_damping = 0.15;
  double collision_margin = 0.001;  ///< metres, around every convex hull
  /// Convex parts with more vertices are thinned (farthest-point subset of the part's vertices,
  /// so the physics hull lies inside the rendered mesh; ~1 mm error on a 64-vertex sphere).
  int max_hull_vertices = 64;
  /// Hulls with at most this many vertices get Bullet's polyhedral (SAT + clipping) contacts:
  /// stable face contacts for boxes; costly for round hulls, which use GJK manifolds.
  int polyhedral_max_vertices = 16;
  double sleep_linear = 0.01;  ///< m/s: slower than this counts as at rest
  double sleep_angular = 0.1;  ///< rad/s
  int rest_steps = 24;         ///< window (steps): no net motion over it -> settled (put to sleep)
  /// Seconds below the sleep thresholds before Bullet itself puts a body to sleep (sets Bullet's
  /// process-wide gDeactivationTime, default 2 s there): resting objects stop costing time.
  /// Worlds that run at the same time (threads) must agree on it.
  double deactivation_time = 0.25;
  /// Objects at rest over two rest windows are frozen (made static, outside every island) until
  /// something moving touches them: a moving object, an arm link, a sinking wall, or a support
  /// that creeps away (docs/bullet.md, "Frozen objects"). A heap then costs what its moving part
  /// costs, not what all of it costs (Bullet wakes a whole island when one body in it moves, and
  /// a heap in a bin is one island).
  /// false: Bullet's island sleeping alone, the behaviour of scenes made before 2026-12-24.
  bool freeze_at_rest = true;
  /// m/s: a moving object faster than this wakes the frozen ones it touches. Higher than
  /// sleep_linear: thawed compounds under load jitter at about 1 cm/s, and a threshold there
  /// keeps whole heaps awake (one 50-object scene: 46 CPU-s at 0.01 m/s, about 5 at 0.05).
  double wake_linear = 0.05;
  double wake_angular = 0.5;  ///< rad/s: or turning faster than this
};

/// The simulated UR5 and how it pushes (see docs/bullet.md for the mounting argument).
struct Ur5Settings {
  /// World pose of the UR5 base frame. Default: mounted upside down on an overhead frame
  /// 0.7 m above the table, 0.38 m beside its centre (base z pointing down). From there the arm
  /// reaches ~96 % of the central 0.8 m x 0.8 m at push heights (all of the drop regions; not
  /// a 0.11 m disk under its own base and the far corners); a pedestal beside the table cannot
  /// reach the far half of a 1 m table (the UR5 reaches ~0.85 m). At 0.7 m the camera's view
  /// cone is only 0.32 m wide, so the folded arm at home is out of view (checked at start-up).
  Pose3d base = default_base();
  double tool_length = 0.12;  ///< m: flange -> tool tip (a closed gripper's fingertip)
  double tool_width = 0.015;  ///< m: square cross-section of the fingertip box
  double tool_mass = 0.3;     ///< kg, added to the last link
  Eigen::Vector3d home_tip = Eigen::Vector3d(-0.25, -0.30, 0.60);  ///< tool tip at home, world
  std::array<double, 6> max_torque = {150, 150, 150, 28, 28, 28};  ///< N m (UR5 ratings)
  double position_gain = 0.2;        ///< motor kp (fraction of the position error removed per step)
  double velocity_gain = 1.0;        ///< motor kd (velocity feed-forward tracking)
  double tool_speed = 0.25;          ///< m/s (mean) along the push sweep
  double travel_speed = 0.5;         ///< m/s (mean) descending to and lifting from the push height
  double joint_speed = 2.0;          ///< rad/s (mean, fastest joint) for joint-space moves
  double approach_height = 0.20;     ///< m: tool tip height above the table while travelling
  double approach_clearance = 0.05;  ///< m above the highest object when that is higher
  double min_push_height = 0.01;     ///< m: Push::start.z is clamped to [min, max]
  double max_push_height = 0.15;
  double backoff_step = 0.025;        ///< m: when the tool lands on an object, retry this far back...
  double max_backoff = 0.10;          ///< m: ...up to this far behind the requested start
  double backoff_lift = 0.04;         ///< m: rise above the contact before stepping back
  double position_tolerance = 0.005;  ///< m: tool tip error that counts as arrived
  double max_tracking_error = 0.03;   ///< m: a larger tip error after the settle time -> failed
  int max_settle_steps = 240;         ///< steps allowed to converge at the end of a segment
  int settle_after_push_steps = 480;  ///< steps for the objects to come to rest after a push

  static Pose3d default_base() {
    Pose3d p = Pose3d::Identity();
    p.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    p.translation() = Eigen::Vector3d(-0.38, 0.0, 0.7);
    return p;
  }
};

/// How the objects of a scene are dropped.
enum class DropMode {
  bin,     ///< inside temporary walls around the drop region, removed once all have fallen
  spread,  ///< uniformly over an open square region (no walls)
};

/// How a cluttered scene is generated (docs/bullet.md, "Scenes").
///
/// Bin drops (the default, dense clutter): objects fall one by one at uniformly random
/// orientations from `drop_height` (raised above whatever already lies below) inside four
/// temporary walls around a `region` x `region` square; each settles before the next; then the
/// walls are removed and the heap settles again, so objects stack and lean. Spread drops: objects
/// fall at random positions over an open `region` square and mostly lie side by side.
struct ClutterSettings {
  int num_objects = 20;  ///< easy / normal / hard: 10 / 15 / 20
  DropMode mode = DropMode::bin;
  double region = 0.35;          ///< m: inner side of the bin, or side of the spread region
  double drop_height = 0.22;     ///< m: release height of the object's centre (bin drops)
  double wall_height = 0.40;     ///< m: height of the temporary walls (bin drops)
  double wall_thickness = 0.02;  ///< m
  /// m/s: 0 removes the walls at once; > 0 sinks them into the table at this speed, starting
  /// level with the heap's top, so the heap spreads gradually instead of collapsing.
  double wall_lowering_speed = 0.0;
  double drop_gap = 0.02;  ///< m: at least this gap above what lies below at release
  /// Bin drops: the walls that stay once the heap has settled in the bin (bit k: +x, -x, +y, -y;
  /// 0 = none, the default), lowered to `kept_wall_height`. They are static, collide with the
  /// objects (not the arm) and are seen by the camera as table (mask 0).
  unsigned kept_walls = 0;
  double kept_wall_height = 0.10;  ///< m
  int max_steps_per_drop = 480;    ///< steps to wait for a dropped object to come to rest
  int max_final_steps = 960;       ///< steps for the whole heap to settle at the end

  static ClutterSettings easy() { return bin(10, kBinSide); }
  static ClutterSettings normal() { return bin(15, kBinSide); }
  static ClutterSettings hard() { return bin(20, kBinSide); }
  /// 20 objects in a narrower bin: deeper stacks.
  static ClutterSettings challenging() { return bin(20, kChallengingBinSide); }
  /// The spread-out scenes of earlier versions: 20 objects over 0.5 m x 0.5 m, side by side.
  static ClutterSettings sparse() { return spread(20, 0.5); }

  /// hard() whose +x and +y walls stay, lowered to kept_wall_height: a heap piled into a corner
  /// (the dose-response's most occluded level).
  static ClutterSettings corner() {
    ClutterSettings s = hard();
    s.kept_walls = 0x5;
    return s;
  }

  /// Every difficulty name for_difficulty() knows. The order is part of every seed: a sweep's
  /// scenes of difficulty i are drawn from derive_seed(seed, i), so new names go at the end.
  static const std::vector<std::string>& difficulties();
  /// A name of difficulties(); throws clutterest::Error naming the known ones otherwise.
  static ClutterSettings for_difficulty(const std::string& name);

  static ClutterSettings bin(int n, double side) {
    ClutterSettings s;
    s.num_objects = n;
    s.mode = DropMode::bin;
    s.region = side;
    return s;
  }
  static ClutterSettings spread(int n, double region) {
    ClutterSettings s;
    s.num_objects = n;
    s.mode = DropMode::spread;
    s.region = region;
    return s;
  }
  /// Backwards-compatible name of spread().
  static ClutterSettings with(int n, double region) { return spread(n, region); }

  /// m: the bin that occludes most once the walls are gone (docs/reproduction.md, "Dense
  /// protocol": narrower bins pile higher and the heap scatters further when the walls go).
  static constexpr double kBinSide = 0.35;
  static constexpr double kChallengingBinSide = 0.30;  ///< m
};

struct SettleReport {
  bool settled = false;  ///< every object at rest for PhysicsSettings::rest_steps steps
  int steps = 0;
};

struct SceneReport {
  bool settled = false;     ///< false: the step limit ran out (flag, not an error)
  int steps = 0;            ///< simulation steps used
  int drops_unsettled = 0;  ///< drops whose wait ran out before the heap was at rest
  double wall_seconds = 0.0;
  double cpu_seconds = 0.0;        ///< CPU time of the generating thread (robust on a loaded machine)
  int objects_off_table = 0;       ///< objects that left the workspace while dropping
  std::vector<int> model_indices;  ///< object i is models[model_indices[i]]
  std::string message;             ///< what did not go as planned, empty otherwise
};

/// What the last execute() did, for logs and tests.
struct PushRecord {
  PushOutcome outcome;
  Push requested;
  Vec3 start = Vec3::Zero();  ///< where the sweep actually began (after backing off)
  Vec3 end = Vec3::Zero();
  int backoffs = 0;  ///< times the descent hit an object and moved back
  int steps = 0;     ///< simulation steps of the whole motion
  double wall_seconds = 0.0;
  double cpu_seconds = 0.0;          ///< CPU time of the pushing thread
  std::vector<Vec3> tip_trajectory;  ///< simulated tool tip, every 4th step
};

/// Everything a BulletWorld is built from.
struct WorldSettings {
  PhysicsSettings physics;
  Ur5Settings arm;
  bool with_arm = true;
  Camera camera = Camera::top_down();
  /// The depth sensor observe() applies to the exact rendering (docs/sensor.md); frame k of a
  /// scene generated with seed s draws from derive_seed(derive_seed(derive_seed(noise_seed, s), k), 1).
  SensorModel sensor = SensorModel::exact();
  float depth_noise = 0.0f;      ///< m: sigma of additive Gaussian depth noise, after the sensor (0 = none)
  std::uint64_t noise_seed = 0;  ///< frame k's additive noise uses derive_seed(noise_seed, k)
  float workspace_half = 0.5f;   ///< m: the table / workspace is [-h, h]^2
};

class BulletWorld {
 public:
  using Settings = WorldSettings;

  BulletWorld();
  explicit BulletWorld(Settings settings);
  ~BulletWorld();
  BulletWorld(BulletWorld&&) noexcept;
  BulletWorld& operator=(BulletWorld&&) noexcept;
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  /// Removes every object and rebuilds the physics world from scratch (table and arm at home).
  void clear();

  /// Adds one dynamic object at `pose` (object frame -> world); returns its index. No settling.
  int add_object(const ObjectModel& model, const Pose& pose);

  /// Steps until every object is at rest (then puts them to sleep) or `max_steps` ran out.
  SettleReport settle(int max_steps);

  /// Clears the world, then drops `clutter.num_objects` random objects from `models` one by one
  /// (bin or spread drops, see ClutterSettings) and settles each (the paper's Sec. IV).
  /// Same seed -> bit-identical scene.
  SceneReport generate(const std::vector<ObjectModel>& models, const ClutterSettings& clutter, std::uint64_t seed);

  // ---- the World concept ----
  /// Top-down RGB-D frame of the objects on the table (mask id k + 1 = object k), rendered
  /// with the core rasteriser at the simulated poses; the arm is sent home first.
  Observation observe();
  /// Frames observed since the scene was built: frame k's sensor noise is drawn from k alone.
  std::uint64_t frames_observed() const;
  /// The next observe() is frame k again (its noise too): views of an unchanged scene repeat
  /// exactly, e.g. after a side run that observed it (run_experiment's rerun without pushes).
  void rewind_frames(std::uint64_t k);
  /// Executes a push with the UR5. Never throws for unreachable/failed pushes: the outcome says.
  PushOutcome execute(const Push& push);

  // ---- ground truth and state ----
  int num_objects() const;
  const ObjectModel& model(int i) const;
  Pose pose(int i) const;  ///< object frame -> world
  std::vector<Pose> poses() const;
  TriangleMesh world_mesh(int i) const;  ///< model mesh at the current pose
  std::vector<TriangleMesh> world_meshes() const;
  bool off_table(int i) const;  ///< left the workspace (removed from the simulation)
  int num_off_table() const;
  std::vector<int> on_table() const;  ///< indices of the objects still on the table

  const PushRecord& last_push() const;
  int pushes_executed() const;  ///< execute() calls with status executed

  // ---- the arm ----
  bool has_arm() const;
  const Ur5Kinematics& kinematics() const;
  Joints arm_joints() const;  ///< simulated joint angles
  Joints home_joints() const;
  /// The arm's reach from home, for the push checks (clutterest_bullet/ur5_reach.hpp): the plan
  /// execute() makes before it moves, without moving. Requires an arm.
  Ur5ReachCheck reach_check() const;
  Pose3d flange_pose() const;    ///< world, from the simulated links (not FK)
  Pose3d tool_tip_pose() const;  ///< world, from the simulated links
  /// World pose of DH frame i (0 = base ... 6 = flange) from the simulated links.
  Pose3d arm_frame(int i) const;
  /// Places the arm at `q` instantly (zero velocity, motor targets = q).
  void teleport_arm(const Joints& q);
  /// Moves the arm home through its motors; false if it did not arrive.
  bool move_home();
  /// True when some part of the arm (link capsules) is inside the camera's view volume.
  bool arm_in_view() const;

  // ---- simulation ----
  void step(int n = 1);
  /// Objects frozen at rest now (PhysicsSettings::freeze_at_rest; always 0 without it).
  int num_frozen() const;
  /// Thaws and wakes every object on the table (after moving objects by hand, say).
  void wake_all();
  double time() const;  ///< simulated seconds since the last clear()
  long long steps() const;
  const Settings& settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The sensor a program's --sensor flag names: "exact" (SensorModel::exact()) or "realistic"
/// (SensorModel::realsense_d435()); throws clutterest::Error otherwise.
SensorModel sensor_by_name(const std::string& name);

static_assert(World<BulletWorld>, "BulletWorld must model the World concept");

}  // namespace clutterest::bullet
