// Ur5Reach: tool-down IK path planning of the UR5 (no Bullet), and the push checker on it.

#include "clutterest_bullet/ur5_reach.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "world_impl.hpp"  // detail::fmt

namespace clutterest::bullet {

using detail::fmt;

Ur5Reach::Ur5Reach(Ur5Settings arm, Ur5Kinematics kin) : arm_(std::move(arm)), kin_(std::move(kin)) {}

Pose3d Ur5Reach::flange_for_tip(const Eigen::Vector3d& tip) const {
  Eigen::Vector3d radial = tip - arm_.base.translation();
  radial.z() = 0.0;
  if (radial.norm() < 1e-6) radial = Eigen::Vector3d::UnitX();
  return flange_pose_with_axis(tip + Eigen::Vector3d(0, 0, arm_.tool_length), -Eigen::Vector3d::UnitZ(), radial);
}

Pose3d Ur5Reach::to_base(const Pose3d& world_pose) const { return arm_.base.inverse(Eigen::Isometry) * world_pose; }

double Ur5Reach::elbow_height(const Joints& q) const { return (arm_.base * kin_.frames(q)[2]).translation().z(); }

IkResult Ur5Reach::ik_tip(const Eigen::Vector3d& tip, const Joints& seed) const {
  return kin_.inverse(to_base(flange_for_tip(tip)), seed);
}

Ur5Reach::PathPlan Ur5Reach::plan(const std::vector<Eigen::Vector3d>& path, const Joints& from) const {
  CLUTTEREST_CHECK(!path.empty(), "Ur5Reach::plan: empty path");
  CLUTTEREST_CHECK(from.allFinite(), "Ur5Reach::plan: joints have NaN or infinite values");
  PathPlan res;
  const std::vector<Joints> sols = kin_.inverse_all(to_base(flange_for_tip(path.front())), from[5]);
  if (sols.empty()) {
    res.message = "waypoint " + fmt(path.front()) + ": pose out of reach (no analytic solution)";
    return res;
  }
  const double wrist_z = path.front().z() + arm_.tool_length;
  std::vector<std::pair<double, Joints>> candidates;
  for (const Joints& s : sols) {
    const IkResult r = kin_.inverse(kin_.forward(s), s);  // s itself, shifted into the limits
    if (!r.ok) continue;
    Joints q = r.q;
    // The 2 pi-equivalent nearest to `from` within the limits.
    for (int i = 0; i < 6; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (int k = -2; k <= 2; ++k) {
        const double v = r.q[i] + k * 2 * kPi;
        if (v < kin_.settings.lower[i] || v > kin_.settings.upper[i]) continue;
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

std::string Ur5Reach::chain_problem(const std::vector<Eigen::Vector3d>& path, const Joints& seed0) const {
  Joints seed = seed0;
  for (const Eigen::Vector3d& p : path) {
    const IkResult r = ik_tip(p, seed);
    if (!r.ok) return "waypoint " + fmt(p) + ": " + r.message;
    if ((r.q - seed).cwiseAbs().maxCoeff() > kMaxJointJump) {
      return "the path crosses a singularity or a joint limit near " + fmt(p);
    }
    seed = r.q;
  }
  return "";
}

Eigen::Vector3d Ur5Reach::sweep_start(const Push& push) const {
  const double height = std::clamp(static_cast<double>(push.start.z()), arm_.min_push_height, arm_.max_push_height);
  return Eigen::Vector3d(push.start.x(), push.start.y(), height);
}

std::vector<Eigen::Vector3d> Ur5Reach::push_tail(const Eigen::Vector3d& from_pt, const Eigen::Vector3d& s,
                                                 const Push& push, double travel) {
  const Eigen::Vector3d e = s + push.distance * push.direction.cast<double>();
  std::vector<Eigen::Vector3d> path = densify(from_pt, s, 0.02);
  for (const auto& p : densify(s, e, 0.01)) path.push_back(p);
  for (const auto& p : densify(e, Eigen::Vector3d(e.x(), e.y(), travel), 0.02)) path.push_back(p);
  return path;
}

Ur5Reach::PathPlan Ur5Reach::plan_push(const Push& push, double travel, const Joints& from) const {
  check_push(push);
  CLUTTEREST_CHECK(std::isfinite(travel), "Ur5Reach::plan_push: the travel height must be finite");
  const Eigen::Vector3d s = sweep_start(push);
  return plan(push_tail(Eigen::Vector3d(s.x(), s.y(), travel), s, push, travel), from);
}

std::vector<Eigen::Vector3d> Ur5Reach::densify(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double spacing) {
  std::vector<Eigen::Vector3d> out;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
  for (int i = 0; i <= n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
  return out;
}

double Ur5ReachCheck::travel_height(const PushContext& ctx) const {
  double top = 0.0;
  for (const float h : ctx.heights.height.data)
    if (!std::isnan(h)) top = std::max(top, static_cast<double>(h));
  return std::max(reach->arm().approach_height, top + reach->arm().approach_clearance);
}

FeasibilityResult Ur5ReachCheck::check(const Push& p, const PushContext& ctx) const {
  FeasibilityResult r;
  r.push = p;
  r.feasible = true;
  if (!reach) return r;
  const Ur5Reach::PathPlan plan = reach->plan_push(p, travel_height(ctx), from);
  if (!plan.ok) {
    r.feasible = false;
    r.reason = "out of the arm's reach: " + plan.message;
  }
  return r;
}

}  // namespace clutterest::bullet
