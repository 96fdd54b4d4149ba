// BulletWorld: motor-driven arm motion (joint and Cartesian moves) and the push.

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "world_impl.hpp"

namespace clutterest::bullet {

using namespace detail;

namespace {

// Smooth 0 -> 1 profile with zero end velocities: 3 t^2 - 2 t^3.
double smoothstep(double t) { return t * t * (3.0 - 2.0 * t); }

}  // namespace

/// The object the tool (last link) touches, or -1.
int BulletWorld::Impl::tool_contact() const {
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

void BulletWorld::Impl::record_tip() {
  if (step_count % 4 == 0) last.tip_trajectory.push_back(tip_world().cast<float>());
}

void BulletWorld::Impl::arm_step() {
  step();
  ++last.steps;
  record_tip();
}

/// Waits for the motors to reach the current target; checks the tip error against `tip`.
BulletWorld::Impl::MotionResult BulletWorld::Impl::converge(const Eigen::Vector3d& tip, const char* what) {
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
BulletWorld::Impl::MotionResult BulletWorld::Impl::joint_move(const Joints& q1, const Eigen::Vector3d& tip1,
                                                              const char* what) {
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
BulletWorld::Impl::MotionResult BulletWorld::Impl::cartesian_move(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                                                  double speed, const char* what,
                                                                  double monitor_above) {
  const double dt = settings.physics.time_step;
  MotionResult r;
  const double length = (p1 - p0).norm();
  // Smoothstep peaks at 1.5x its mean speed: stretch the duration accordingly.
  const int n = std::max(1, static_cast<int>(std::ceil(1.5 * length / speed / dt)));
  Joints prev = arm->target();
  for (int s = 1; s <= n; ++s) {
    const Eigen::Vector3d p = p0 + smoothstep(static_cast<double>(s) / n) * (p1 - p0);
    const IkResult ik = reach.ik_tip(p, prev);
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

bool BulletWorld::Impl::move_home() {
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

PushOutcome BulletWorld::Impl::execute(const Push& push) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = thread_cpu_seconds();
  check_push(push);
  last = PushRecord{};
  last.requested = push;
  PushOutcome& out = last.outcome;
  auto finish = [&](PushStatus status, std::string message) -> PushOutcome {
    out.status = status;
    out.message = std::move(message);
    last.wall_seconds = seconds_since(t0);
    last.cpu_seconds = thread_cpu_seconds() - c0;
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
  const double travel = std::max(a.approach_height, top_all() + a.approach_clearance);
  const Eigen::Vector3d dir = push.direction.cast<double>();
  Eigen::Vector3d start = reach.sweep_start(push);
  const double height = start.z();
  // Tip waypoints from `from` down to the sweep start s, along the sweep, and up again.
  auto tail_for = [&](const Eigen::Vector3d& from_pt, const Eigen::Vector3d& s) {
    return Ur5Reach::push_tail(from_pt, s, push, travel);
  };
  const Ur5Reach::PathPlan first = reach.plan_push(push, travel, arm->target());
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
    std::vector<Eigen::Vector3d> rest = Ur5Reach::densify(tip, up, 0.02);
    for (const auto& p : Ur5Reach::densify(up, next_up, 0.01)) rest.push_back(p);
    for (const auto& p : tail_for(next_up, next)) rest.push_back(p);
    const std::string problem = reach.chain_problem(rest, arm->target());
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
    return finish(PushStatus::collision,
                  "descent blocked within " + metres(a.max_backoff) + " behind the start: " + why);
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

}  // namespace clutterest::bullet
