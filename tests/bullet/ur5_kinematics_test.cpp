#include "clutterest_bullet/ur5_kinematics.hpp"

#include <catch2/catch.hpp>

#include <cmath>

#include "clutterest/core/random.hpp"

using namespace clutterest::bullet;

namespace {

// The DH chain rebuilt from elementary rotations and translations (independent of dh_transform).
Pose3d reference_fk(const Joints& q) {
  const double d[6] = {0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823};
  const double a[6] = {0.0, -0.425, -0.39225, 0.0, 0.0, 0.0};
  const double alpha[6] = {kPi / 2, 0.0, 0.0, kPi / 2, -kPi / 2, 0.0};
  Pose3d t = Pose3d::Identity();
  for (int i = 0; i < 6; ++i) {
    t = t * Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, d[i]) *
        Eigen::Translation3d(a[i], 0, 0) * Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX());
  }
  return t;
}

// Largest entry difference of two transforms (scalar loop: GCC 12 warns spuriously on AVX-512
// reductions of 4 x 4 double matrices).
double max_abs_diff(const Pose3d& a, const Pose3d& b) {
  double m = 0.0;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m = std::max(m, std::abs(a.matrix()(r, c) - b.matrix()(r, c)));
  return m;
}

Joints random_joints(clutterest::Rng& rng) {
  Joints q;
  for (int i = 0; i < 6; ++i) q[i] = rng.uniform(-kPi, kPi);
  return q;
}

}  // namespace

TEST_CASE("UR5 FK: all zeros gives the flange at (a2 + a3, -(d4 + d6), d1 - d5)", "[bullet][ur5]") {
  const Ur5Kinematics kin;
  const Pose3d f = kin.forward(Joints::Zero());
  // By hand from the DH table: the arm stretched along base x, the wrist offsets along -y and -z.
  CHECK(f.translation().x() == Approx(-0.425 - 0.39225).margin(1e-12));
  CHECK(f.translation().y() == Approx(-(0.10915 + 0.0823)).margin(1e-12));
  CHECK(f.translation().z() == Approx(0.089159 - 0.09465).margin(1e-12));
  // Flange axes: x = base x, y = base z, z (tool axis) = base -y.
  CHECK((f.linear().col(0) - Eigen::Vector3d::UnitX()).norm() < 1e-12);
  CHECK((f.linear().col(1) - Eigen::Vector3d::UnitZ()).norm() < 1e-12);
  CHECK((f.linear().col(2) + Eigen::Vector3d::UnitY()).norm() < 1e-12);
}

TEST_CASE("UR5 FK: upright arm reaches d1 - a2 - a3 above the base", "[bullet][ur5]") {
  const Ur5Kinematics kin;
  Joints q;
  q << 0, -kPi / 2, 0, -kPi / 2, 0, 0;
  const auto fr = kin.frames(q);
  // Elbow and wrist 1 stacked above the shoulder.
  CHECK(fr[3].translation().z() == Approx(0.089159 + 0.425 + 0.39225).margin(1e-12));
  CHECK(fr[3].translation().head<2>().norm() < 1e-12);
}

TEST_CASE("UR5 FK matches independent matrix products at random configurations", "[bullet][ur5]") {
  const Ur5Kinematics kin;
  clutterest::Rng rng(3);
  for (int k = 0; k < 50; ++k) {
    const Joints q = random_joints(rng);
    const Pose3d a = kin.forward(q), b = reference_fk(q);
    REQUIRE(max_abs_diff(a, b) < 1e-12);
  }
}

TEST_CASE("UR5 IK round trip: FK(IK(x)) = x for random reachable poses", "[bullet][ur5]") {
  const Ur5Kinematics kin;
  clutterest::Rng rng(11);
  int tried = 0;
  for (int k = 0; k < 200; ++k) {
    const Joints q = random_joints(rng);
    const Pose3d target = kin.forward(q);
    const std::vector<Joints> all = kin.inverse_all(target, q[5]);
    REQUIRE(!all.empty());
    for (const Joints& s : all) REQUIRE(Ur5Kinematics::pose_error(kin.forward(s), target) < 1e-6);
    // The generating configuration is among the solutions (up to 2 pi).
    double best = 1e9;
    for (const Joints& s : all) {
      double e = 0;
      for (int i = 0; i < 6; ++i) e = std::max(e, std::abs(wrap_angle(s[i] - q[i])));
      best = std::min(best, e);
    }
    CHECK(best < 1e-6);
    const IkResult r = kin.inverse(target, random_joints(rng));
    REQUIRE(r.ok);
    CHECK(r.position_error < 1e-3);
    CHECK((kin.forward(r.q).translation() - target.translation()).norm() < 1e-9);
    CHECK(kin.within_limits(r.q));
    ++tried;
  }
  CHECK(tried == 200);
}

TEST_CASE("UR5 IK: the seed's own pose returns the seed", "[bullet][ur5]") {
  const Ur5Kinematics kin;
  clutterest::Rng rng(5);
  for (int k = 0; k < 50; ++k) {
    Joints q = random_joints(rng);
    q[2] = std::clamp(q[2], -3.0, 3.0);
    if (std::abs(std::sin(q[4])) < 0.05) continue;  // wrist singularity: theta6 is free
    const IkResult r = kin.inverse(kin.forward(q), q);
    REQUIRE(r.ok);
    CHECK((r.q - q).norm() < 1e-6);
  }
}

TEST_CASE("UR5 IK respects joint limits and reports unreachable poses", "[bullet][ur5]") {
  Ur5Kinematics kin;
  // Elbow limited to [0, pi]: only elbow-positive solutions remain.
  kin.settings.lower[2] = 0.0;
  clutterest::Rng rng(9);
  for (int k = 0; k < 50; ++k) {
    const Joints q = random_joints(rng);
    const IkResult r = kin.inverse(kin.forward(q), Joints::Zero());
    if (r.ok) {
      CHECK(kin.within_limits(r.q));
      CHECK(r.q[2] >= 0.0);
    } else {
      CHECK(!r.message.empty());
    }
  }
  // 2 m away: beyond the reach (~0.95 m).
  Pose3d far = Pose3d::Identity();
  far.translation() = Eigen::Vector3d(2.0, 0.0, 0.3);
  const IkResult r = Ur5Kinematics{}.inverse(far, Joints::Zero());
  CHECK_FALSE(r.ok);
  CHECK(r.message.find("reach") != std::string::npos);
}

TEST_CASE("flange_pose_with_axis builds an orthonormal frame with the requested z", "[bullet][ur5]") {
  const Pose3d p =
      flange_pose_with_axis(Eigen::Vector3d(0.1, 0.2, 0.3), -Eigen::Vector3d::UnitZ(), Eigen::Vector3d(1, 1, 0));
  CHECK((p.linear().transpose() * p.linear() - Eigen::Matrix3d::Identity()).norm() < 1e-12);
  CHECK(p.linear().determinant() == Approx(1.0));
  CHECK((p.linear().col(2) + Eigen::Vector3d::UnitZ()).norm() < 1e-12);
  CHECK(std::abs(p.linear().col(0).dot(Eigen::Vector3d(1, -1, 0))) < 1e-12);
}
