#pragma once
// UR5 kinematics from the published Denavit-Hartenberg parameters (CB3; docs/bullet.md):
// forward kinematics, the analytic closed-form inverse (all up to 8 solutions, after Hawkins,
// "Analytic Inverse Kinematics for the Universal Robots UR-5/UR-10 Arms", 2013, re-derived
// here), and the nearest solution to a seed configuration within the joint limits.
//
// Standard DH: frame i = frame (i-1) * Rz(theta_i) * Tz(d_i) * Tx(a_i) * Rx(alpha_i).
// Header-only, Eigen only (double precision: the IK is exact to ~1e-12 m).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "clutterest/core/error.hpp"

namespace clutterest::bullet {

using Joints = Eigen::Matrix<double, 6, 1>;
using Pose3d = Eigen::Isometry3d;

inline constexpr double kPi = 3.14159265358979323846;

/// The DH table of a UR arm (metres, radians).
struct DhTable {
  std::array<double, 6> d{};
  std::array<double, 6> a{};
  std::array<double, 6> alpha{};

  /// The published UR5 (CB3) parameters.
  static DhTable ur5() {
    DhTable t;
    t.d = {0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823};
    t.a = {0.0, -0.425, -0.39225, 0.0, 0.0, 0.0};
    t.alpha = {kPi / 2, 0.0, 0.0, kPi / 2, -kPi / 2, 0.0};
    return t;
  }
};

/// One DH transform: Rz(theta) * Tz(d) * Tx(a) * Rx(alpha).
inline Pose3d dh_transform(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  Pose3d t = Pose3d::Identity();
  t.matrix() << ct, -st * ca, st * sa, a * ct,  //
      st, ct * ca, -ct * sa, a * st,            //
      0, sa, ca, d,                             //
      0, 0, 0, 1;
  return t;
}

/// Angle wrapped to (-pi, pi].
inline double wrap_angle(double x) {
  x = std::remainder(x, 2.0 * kPi);
  if (x <= -kPi) x += 2.0 * kPi;
  return x;
}

struct IkResult {
  bool ok = false;
  Joints q = Joints::Zero();
  double position_error = std::numeric_limits<double>::infinity();  ///< |FK(q) - target|, metres
  int solutions = 0;    ///< analytic solutions found (before the joint-limit filter)
  std::string message;  ///< why it failed, empty on success
};

class Ur5Kinematics {
 public:
  struct Settings {
    DhTable dh = DhTable::ur5();
    Joints lower = (Joints() << -2 * kPi, -2 * kPi, -kPi, -2 * kPi, -2 * kPi, -2 * kPi).finished();
    Joints upper = (Joints() << 2 * kPi, 2 * kPi, kPi, 2 * kPi, 2 * kPi, 2 * kPi).finished();
    double tolerance = 1e-6;  ///< metres / radians: FK(q) must reproduce the target this well
  };

  Settings settings;

  Ur5Kinematics() = default;
  explicit Ur5Kinematics(Settings s) : settings(std::move(s)) {}

  /// Base -> frame i for i = 0..6 (frame 0 = base, frame 6 = flange).
  std::array<Pose3d, 7> frames(const Joints& q) const {
    CLUTTEREST_CHECK(q.allFinite(), "Ur5Kinematics::frames: joint vector has NaN or infinite values");
    const auto& dh = settings.dh;
    std::array<Pose3d, 7> f;
    f[0] = Pose3d::Identity();
    for (int i = 0; i < 6; ++i) f[i + 1] = f[i] * dh_transform(q[i], dh.d[i], dh.a[i], dh.alpha[i]);
    return f;
  }

  /// Base -> flange.
  Pose3d forward(const Joints& q) const { return frames(q)[6]; }

  bool within_limits(const Joints& q) const {
    return (q.array() >= settings.lower.array() - 1e-12).all() && (q.array() <= settings.upper.array() + 1e-12).all();
  }

  /// All analytic solutions (each joint wrapped to (-pi, pi]) for a base -> flange pose, up to 8.
  /// `theta6_if_singular` is used for joint 6 where the wrist is singular (sin theta5 = 0).
  std::vector<Joints> inverse_all(const Pose3d& flange, double theta6_if_singular = 0.0) const {
    CLUTTEREST_CHECK(flange.matrix().allFinite(), "Ur5Kinematics::inverse_all: target pose is not finite");
    const auto& dh = settings.dh;
    const double d1 = dh.d[0], d4 = dh.d[3], d6 = dh.d[5];
    const double a2 = dh.a[1], a3 = dh.a[2];
    std::vector<Joints> out;
    const Eigen::Vector3d p06 = flange.translation();
    const Eigen::Vector3d p05 = p06 - d6 * flange.linear().col(2);
    (void)d1;

    // theta1: frame 5's origin lies at distance d4 from the plane of joints 2-4:
    // p05x s1 - p05y c1 = d4  ->  r sin(theta1 - psi) = d4.
    const double r = std::hypot(p05.x(), p05.y());
    if (r < std::abs(d4) - 1e-12) return out;
    const double psi = std::atan2(p05.y(), p05.x());
    const double phi = std::asin(std::clamp(d4 / r, -1.0, 1.0));
    for (const double t1 : {psi + phi, psi + kPi - phi}) {
      const double s1 = std::sin(t1), c1 = std::cos(t1);
      // theta5: p06x s1 - p06y c1 = d4 + d6 cos(theta5).
      const double c5 = (p06.x() * s1 - p06.y() * c1 - d4) / d6;
      if (std::abs(c5) > 1.0 + 1e-9) continue;
      const double a5 = std::acos(std::clamp(c5, -1.0, 1.0));
      const Pose3d t01 = dh_transform(t1, dh.d[0], dh.a[0], dh.alpha[0]);
      const Pose3d t16 = t01.inverse(Eigen::Isometry) * flange;
      for (const double t5 : {a5, -a5}) {
        // theta6 from the third row of R16 = Rz(theta234) Ry(-theta5) Rz(theta6):
        // (s5 c6, -s5 s6, c5).
        const double s5 = std::sin(t5);
        double t6 = theta6_if_singular;
        if (std::abs(s5) > 1e-10) {
          t6 = std::atan2(-t16.linear()(2, 1) / s5, t16.linear()(2, 0) / s5);
        }
        const Pose3d t45 = dh_transform(t5, dh.d[4], dh.a[4], dh.alpha[4]);
        const Pose3d t56 = dh_transform(t6, dh.d[5], dh.a[5], dh.alpha[5]);
        const Pose3d t14 = t16 * (t45 * t56).inverse(Eigen::Isometry);
        // Origin of frame 3 in frame 1 (frame 3's z is frame 4's y): planar 2R problem.
        const Eigen::Vector3d p13 = t14 * Eigen::Vector3d(0.0, -d4, 0.0);
        const double l2 = p13.x() * p13.x() + p13.y() * p13.y();
        const double c3 = (l2 - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
        if (std::abs(c3) > 1.0 + 1e-9) continue;
        const double a3c = std::acos(std::clamp(c3, -1.0, 1.0));
        for (const double t3 : {a3c, -a3c}) {
          const double t2 = std::atan2(p13.y(), p13.x()) - std::atan2(a3 * std::sin(t3), a2 + a3 * std::cos(t3));
          const double t234 = std::atan2(t14.linear()(1, 0), t14.linear()(0, 0));
          const double t4 = t234 - t2 - t3;
          Joints q;
          q << t1, t2, t3, t4, t5, t6;
          for (int i = 0; i < 6; ++i) q[i] = wrap_angle(q[i]);
          if (pose_error(forward(q), flange) < settings.tolerance) out.push_back(q);
        }
      }
    }
    return out;
  }

  /// The solution nearest to `seed` (each joint shifted by multiples of 2 pi to the value closest
  /// to the seed that lies within the limits). Fails (ok = false) when the pose is out of reach
  /// or every solution violates the limits.
  IkResult inverse(const Pose3d& flange, const Joints& seed) const {
    CLUTTEREST_CHECK(seed.allFinite(), "Ur5Kinematics::inverse: seed has NaN or infinite values");
    IkResult res;
    const std::vector<Joints> sols = inverse_all(flange, seed[5]);
    res.solutions = static_cast<int>(sols.size());
    if (sols.empty()) {
      res.message = "pose out of reach (no analytic solution)";
      return res;
    }
    double best = std::numeric_limits<double>::infinity();
    for (const Joints& s : sols) {
      Joints q;
      bool ok = true;
      for (int i = 0; i < 6 && ok; ++i) {
        ok = nearest_within_limits(s[i], seed[i], settings.lower[i], settings.upper[i], q[i]);
      }
      if (!ok) continue;
      const double cost = (q - seed).squaredNorm();
      if (cost < best) {
        best = cost;
        res.q = q;
      }
    }
    if (!std::isfinite(best)) {
      res.message = "all " + std::to_string(sols.size()) + " solutions violate the joint limits";
      return res;
    }
    res.ok = true;
    res.position_error = (forward(res.q).translation() - flange.translation()).norm();
    return res;
  }

  /// Max of position error (m) and rotation error (rad) between two poses.
  static double pose_error(const Pose3d& a, const Pose3d& b) {
    const double dp = (a.translation() - b.translation()).norm();
    const double dr = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
    return std::max(dp, dr);
  }

 private:
  static bool nearest_within_limits(double value, double seed, double lo, double hi, double& out) {
    // Candidates value + 2 pi k; take the one closest to the seed inside [lo, hi].
    const double k0 = std::round((seed - value) / (2.0 * kPi));
    bool found = false;
    double best = std::numeric_limits<double>::infinity();
    for (int dk = -2; dk <= 2; ++dk) {
      const double v = value + (k0 + dk) * 2.0 * kPi;
      if (v < lo - 1e-12 || v > hi + 1e-12) continue;
      if (std::abs(v - seed) < best) {
        best = std::abs(v - seed);
        out = std::clamp(v, lo, hi);
        found = true;
      }
    }
    return found;
  }
};

/// Base -> flange pose whose z axis (the tool axis) is `tool_axis` (unit, base frame), with the
/// flange's x axis as close as possible to `x_hint`.
inline Pose3d flange_pose_with_axis(const Eigen::Vector3d& position, const Eigen::Vector3d& tool_axis,
                                    const Eigen::Vector3d& x_hint) {
  const Eigen::Vector3d z = tool_axis.normalized();
  Eigen::Vector3d x = x_hint - x_hint.dot(z) * z;
  if (x.norm() < 1e-9) x = z.unitOrthogonal();
  x.normalize();
  Pose3d p = Pose3d::Identity();
  p.linear().col(0) = x;
  p.linear().col(1) = z.cross(x);
  p.linear().col(2) = z;
  p.translation() = position;
  return p;
}

}  // namespace clutterest::bullet
