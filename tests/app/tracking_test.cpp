#include "clutterest_app/tracking.hpp"

#include <catch2/catch.hpp>

#include "clutterest/geometry/sampling.hpp"
#include "clutterest/objects/primitives.hpp"

using namespace clutterest;

namespace {
// A box with a smaller box on one corner: no symmetry lets a registration land elsewhere.
Cloud corner_boxes(Eigen::Index n, std::uint64_t seed) {
  const TriangleMesh big = make_box(Vec3(0.08f, 0.05f, 0.04f));
  const TriangleMesh small =
      transformed(make_box(Vec3(0.03f, 0.02f, 0.03f)), pose_from_xyz_yaw(Vec3(0.02f, 0.01f, 0.03f), 0.0f));
  return sample_surface(merged(big, small), n, seed);
}
}  // namespace

TEST_CASE("tracking registration: the compiled chain recovers a known transform, screening is coarser",
          "[app][registration]") {
  const Cloud target = corner_boxes(3000, 1);
  const Pose truth = pose_from_xyz_yaw(Vec3(0.012f, -0.008f, 0.003f), 0.2f);
  const Cloud source = transform(truth.inverse(Eigen::Isometry), corner_boxes(2000, 2));  // truth * source ~ target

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
