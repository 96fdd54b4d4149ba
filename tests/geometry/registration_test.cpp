#include "clutterest/geometry/registration.hpp"

#include <catch2/catch.hpp>

using namespace clutterest;

namespace {
// A test double that returns a fixed answer.
struct Fixed {
  RegistrationResult answer;
  RegistrationResult align(const Cloud&, const Cloud&, const Pose&) const { return answer; }
};
static_assert(Registration<Fixed>);
// Adds a fixed step to the guess.
struct Step {
  Pose step = Pose::Identity();
  bool converged = true;
  RegistrationResult align(const Cloud&, const Cloud&, const Pose& guess) const {
    RegistrationResult r;
    r.transform = step * guess;
    r.converged = converged;
    r.fitness = 1.0;
    return r;
  }
};
}  // namespace

TEST_CASE("alignment quality: inliers, RMSE and truncated cost on an exact case", "[registration]") {
  // Target: points on the x axis every 1 cm. Source: the same points lifted by 2 mm, plus one
  // far away.
  Cloud target(3, 11), source(3, 12);
  for (int i = 0; i <= 10; ++i) {
    target.col(i) = Vec3(0.01f * static_cast<float>(i), 0.0f, 0.0f);
    source.col(i) = Vec3(0.01f * static_cast<float>(i), 0.0f, 0.002f);
  }
  source.col(11) = Vec3(0.0f, 1.0f, 0.0f);
  const KdTree tree(target);
  const AlignmentQuality q = alignment_quality(source, tree, Pose::Identity(), 0.005f);
  CHECK(q.inliers == 11);
  CHECK(q.inlier_fraction == Approx(11.0f / 12.0f));
  CHECK(q.inlier_rmse == Approx(0.002f));
  CHECK(q.truncated_cost == Approx((11.0f * 0.16f + 1.0f) / 12.0f));
  // Moving the source down by 2 mm makes the inliers exact.
  const Pose down = pose_from_xyz_yaw(Vec3(0.0f, 0.0f, -0.002f), 0.0f);
  const AlignmentQuality e = alignment_quality(source, tree, down, 0.005f);
  CHECK(e.inlier_rmse == Approx(0.0f).margin(1e-6));
  CHECK_THROWS_AS(alignment_quality(source, tree, down, 0.0f), Error);
}

TEST_CASE("rotation, tilt and pose errors", "[registration]") {
  const Pose yaw = pose_from_xyz_yaw(Vec3(0.1f, 0.0f, 0.0f), 0.3f);
  CHECK(rotation_angle(yaw) == Approx(0.3f));
  CHECK(tilt_angle(yaw) == Approx(0.0f).margin(1e-6));
  Pose tipped = Pose::Identity();
  tipped.linear() = Eigen::AngleAxisf(0.4f, Vec3::UnitX()).toRotationMatrix();
  CHECK(tilt_angle(tipped) == Approx(0.4f));
  CHECK(rotation_angle(tipped) == Approx(0.4f));
  // Same motion, measured at the point it moves: a rotation about that point only.
  const Vec3 c(0.3f, 0.2f, 0.0f);
  const Pose about_c = Eigen::Translation3f(c) * Eigen::AngleAxisf(0.1f, Vec3::UnitZ()) * Eigen::Translation3f(-c);
  const PoseError e = pose_error(about_c, Pose::Identity(), c);
  CHECK(e.translation == Approx(0.0f).margin(1e-6));
  CHECK(e.rotation == Approx(0.1f));
}

TEST_CASE("chained registration starts the second policy from the first one's result", "[registration]") {
  ChainedRegistration<Step, Step> chain;
  chain.first.step = pose_from_xyz_yaw(Vec3(0.01f, 0.0f, 0.0f), 0.0f);
  chain.second.step = pose_from_xyz_yaw(Vec3(0.0f, 0.02f, 0.0f), 0.1f);
  const Cloud c = Cloud::Zero(3, 3);
  const RegistrationResult r = chain.align(c, c, Pose::Identity());
  CHECK(r.converged);
  CHECK(r.transform.isApprox(chain.second.step * chain.first.step));
  chain.first.converged = false;
  CHECK_FALSE(chain.align(c, c, Pose::Identity()).converged);
}
