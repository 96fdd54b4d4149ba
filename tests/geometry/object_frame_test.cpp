#include "clutterest/geometry/object_frame.hpp"

#include <catch2/catch.hpp>

#include <cmath>

#include "clutterest/core/random.hpp"

using namespace clutterest;

namespace {
// Distance between two yaws modulo pi (a principal axis has no sign).
double axis_angle_difference(double a, double b) {
  double d = std::fmod(std::abs(a - b), M_PI);
  return std::min(d, M_PI - d);
}

// Points filling a 0.2 x 0.05 rectangle footprint (long side along the local x axis), at heights
// 0..0.1, rotated by `yaw` and moved to `centre`.
Cloud rectangle_cloud(float yaw, const Vec3& centre, std::uint64_t seed, Eigen::Index n = 4000) {
  Rng rng(seed);
  Cloud local(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    local.col(i) =
        Vec3(float(rng.uniform(-0.1, 0.1)), float(rng.uniform(-0.025, 0.025)), float(rng.uniform(-0.05, 0.05)));
  }
  return transform(pose_from_xyz_yaw(centre, yaw), local);
}
}  // namespace

TEST_CASE("object_frame: to_world and to_object are exact inverses", "[geometry][object_frame]") {
  ObjectFrame f;
  f.centroid = Vec3(0.3f, -0.2f, 0.05f);
  f.yaw = 1.1f;
  CHECK((f.to_world() * f.to_object()).matrix().isIdentity(1e-6f));
  CHECK((f.to_object() * f.to_world()).matrix().isIdentity(1e-6f));
  // The object origin is the centroid; object x is the yaw direction in the world.
  CHECK((f.to_world() * Vec3::Zero()).isApprox(f.centroid));
  CHECK(f.to_world().linear().col(0).isApprox(Vec3(std::cos(1.1f), std::sin(1.1f), 0.0f)));
  CHECK(f.to_world().linear().col(2).isApprox(Vec3::UnitZ()));
}

TEST_CASE("object_frame: recovers the centroid and the yaw of an elongated rectangle", "[geometry][object_frame]") {
  const Vec3 centre(0.4f, -0.3f, 0.05f);
  for (float yaw : {0.0f, 0.3f, -0.7f, 1.2f, -1.5f, 1.5707f, 2.5f, -3.0f}) {
    const Cloud cloud = rectangle_cloud(yaw, centre, 17);
    const ObjectFrame f = object_frame(cloud);
    INFO("yaw " << yaw << " recovered " << f.yaw);
    CHECK(f.yaw > -M_PI / 2);
    CHECK(f.yaw <= M_PI / 2);
    CHECK(axis_angle_difference(f.yaw, yaw) < 0.02);
    CHECK((f.centroid - cloud.rowwise().mean()).norm() < 1e-6f);
    CHECK((f.centroid - centre).norm() < 0.005f);
    // In the object frame the long side lies along x.
    const Cloud local = transform(f.to_object(), cloud);
    const Vec3 spread = (local.colwise() - local.rowwise().mean()).cwiseAbs().rowwise().maxCoeff();
    CHECK(spread.x() == Approx(0.1f).margin(0.002f));
    CHECK(spread.y() == Approx(0.025f).margin(0.002f));
    // Round trip of the cloud.
    CHECK(transform(f.to_world(), local).isApprox(cloud, 1e-5f));
  }
}

TEST_CASE("object_frame: yaw ignores heights, far from the origin still exact", "[geometry][object_frame]") {
  Cloud cloud = rectangle_cloud(0.9f, Vec3(0.5f, 0.5f, 0.0f), 3);
  const ObjectFrame a = object_frame(cloud);
  cloud.row(2) *= 5.0f;
  const ObjectFrame b = object_frame(cloud);
  CHECK(b.yaw == Approx(a.yaw).margin(1e-6f));
  const ObjectFrame far = object_frame(rectangle_cloud(-0.4f, Vec3(1000.0f, -500.0f, 3.0f), 5));
  CHECK(axis_angle_difference(far.yaw, -0.4) < 0.02);
}

TEST_CASE("object_frame: bad input throws clutterest::Error", "[geometry][object_frame]") {
  CHECK_THROWS_AS(object_frame(Cloud(3, 0)), Error);
  Cloud nan = Cloud::Zero(3, 4);
  nan(0, 2) = std::nanf("");
  CHECK_THROWS_AS(object_frame(nan), Error);
  // A single point is a valid (if degenerate) footprint.
  const ObjectFrame one = object_frame(Cloud::Ones(3, 1));
  CHECK(one.centroid.isApprox(Vec3::Ones()));
  CHECK(std::isfinite(one.yaw));
}
