#pragma once
// The UR5's reach for tool-down pushes, without Bullet: the IK path planning the simulated arm
// runs before it moves (BulletWorld::execute), and a push checker built on it, so that a push the
// arm cannot follow is refused before it is chosen.
//
//   Ur5ReachCheck reach = world.reach_check();          // the world's mount, tool and home
//   FeasibilityResult r = reach.check(push, ctx);      // every waypoint has a continuous IK

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "clutterest/interaction/feasibility.hpp"
#include "clutterest/interaction/push.hpp"
#include "clutterest_bullet/bullet_world.hpp"
#include "clutterest_bullet/ur5_kinematics.hpp"

namespace clutterest::bullet {

/// Tool-down IK paths of a UR5 mounted at Ur5Settings::base with its tool along the flange's z.
class Ur5Reach {
 public:
  struct PathPlan {
    bool ok = false;
    Joints above = Joints::Zero();  ///< joints at path[0], the branch the whole path follows
    std::string message;            ///< why there is no plan; empty when ok
  };
  /// Largest joint change between path waypoints <= 2 cm apart (rad) before a plan is refused.
  static constexpr double kMaxJointJump = 0.35;

  explicit Ur5Reach(Ur5Settings arm = {}, Ur5Kinematics kin = Ur5Kinematics{});

  const Ur5Settings& arm() const { return arm_; }
  const Ur5Kinematics& kinematics() const { return kin_; }

  /// World-frame flange pose for a tool-down tip at `tip` (flange x radial from the base).
  Pose3d flange_for_tip(const Eigen::Vector3d& tip) const;
  Pose3d to_base(const Pose3d& world_pose) const;
  /// Height of the elbow (DH frame 3 origin) in the world: higher is safer over the heap.
  double elbow_height(const Joints& q) const;
  /// The IK solution for the tool-down tip nearest to `seed` within the joint limits.
  IkResult ik_tip(const Eigen::Vector3d& tip, const Joints& seed) const;
  /// An IK branch that follows the whole tool-down path continuously: candidates are all
  /// analytic solutions at path[0] (elbow up first, then nearest to `from`), each chained along
  /// the path and rejected at a waypoint without solution or with a joint jump.
  PathPlan plan(const std::vector<Eigen::Vector3d>& path, const Joints& from) const;
  /// Follows the path from `seed` by nearest IK solutions: "" or the first problem.
  std::string chain_problem(const std::vector<Eigen::Vector3d>& path, const Joints& seed) const;

  /// The sweep start of `push`: its start with z clamped to [min_push_height, max_push_height].
  Eigen::Vector3d sweep_start(const Push& push) const;
  /// Tip waypoints from `from_pt` down to the sweep start `s`, along the push, up to `travel`.
  static std::vector<Eigen::Vector3d> push_tail(const Eigen::Vector3d& from_pt, const Eigen::Vector3d& s,
                                                const Push& push, double travel);
  /// The plan for the whole push from above its start at `travel` height, from joints `from`.
  PathPlan plan_push(const Push& push, double travel, const Joints& from) const;

  static std::vector<Eigen::Vector3d> densify(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double spacing);

 private:
  Ur5Settings arm_;
  Ur5Kinematics kin_;
};

/// Refuses a push the arm cannot follow: above the start at the travel height, down to the push
/// height, along the sweep and up again, every waypoint needs a continuous IK solution
/// (Ur5Reach::plan_push). The travel height is the arm's approach height, or the highest point of
/// the observed height map plus the approach clearance when that is higher, as the arm moves.
struct Ur5ReachCheck {
  static constexpr std::string_view name = "arm-reach";
  std::shared_ptr<const Ur5Reach> reach;  ///< null: every push passes
  Joints from = Joints::Zero();           ///< the arm's joints when it starts a push (home)

  /// The travel height over the observed heap.
  double travel_height(const PushContext& ctx) const;
  FeasibilityResult check(const Push& p, const PushContext& ctx) const;
};
static_assert(PushChecker<Ur5ReachCheck>);

}  // namespace clutterest::bullet
