#include "clutterest_app/tracking.hpp"

#include <catch2/catch.hpp>

#include "../explore/memory_fixtures.hpp"

using namespace clutterest;
using memory_test::asymmetric_surface;

TEST_CASE("tracking registration: the compiled chain recovers a known transform, screening is coarser",
          "[app][registration]") {
  const Cloud target = asymmetric_surface(3000, 1);
  const Pose truth = pose_from_xyz_yaw(Vec3(0.012f, -0.008f, 0.003f), 0.2f);
  const Cloud source =
      transform(truth.inverse(Eigen::Isometry), asymmetric_surface(2000, 2));  // truth * source ~ target

  const clutterest_app::TrackingRegistration tracking;
  const RegistrationResult r = tracking.align(source, target, Pose::Identity());
  CHECK(r.converged);
  CHECK((r.transform.translation() - truth.translation()).norm() < 1e-3f);
  CHECK(Eigen::AngleAxisf(r.transform.linear().transpose() * truth.linear()).angle() <
        0.5f * 3.14159265f / 180.0f);  // half a degree

  const clutterest_app::TrackingRegistration copy = tracking;  // shares the chain
  CHECK(copy.impl == tracking.impl);
  CHECK(copy.align(source, target, Pose::Identity()).transform.matrix() == r.transform.matrix());

  // Pass 2's screening: one 2 cm GICP stage and one 8 mm ICP stage of 10 iterations each, so it
  // stops short of the tracking chain's answer.
  const RegistrationResult s =
      clutterest_app::TrackingRegistration::screening().align(source, target, Pose::Identity());
  CHECK(s.transform.matrix() != r.transform.matrix());
  CHECK((s.transform.translation() - truth.translation()).norm() < 0.01f);

  clutterest_app::TrackingRegistration none;
  none.impl.reset();
  CHECK_THROWS_WITH(none.align(source, target, Pose::Identity()), Catch::Contains("no registration"));
}
