#include "clutterest/core/types.hpp"

#include <catch2/catch.hpp>

#include <limits>

using namespace clutterest;

TEST_CASE("transform applies rotation then translation to every column", "[core]") {
  const Pose p = pose_from_xyz_yaw(Vec3(1, 2, 3), 1.5707963267948966f);
  Cloud c(3, 2);
  c << 1, 0,  //
      0, 1,   //
      0, 0;
  const Cloud t = transform(p, c);
  CHECK(t(0, 0) == Approx(1.0f).margin(1e-6));
  CHECK(t(1, 0) == Approx(3.0f).margin(1e-6));
  CHECK(t(0, 1) == Approx(0.0f).margin(1e-6));
  CHECK(t(1, 1) == Approx(2.0f).margin(1e-6));
  CHECK(t(2, 1) == Approx(3.0f).margin(1e-6));
}

TEST_CASE("check_cloud rejects empty and non-finite clouds", "[core]") {
  CHECK_THROWS_WITH(check_cloud(Cloud(3, 0), "partial"), Catch::Contains("partial needs at least 1"));
  Cloud c = Cloud::Zero(3, 4);
  CHECK_NOTHROW(check_cloud(c, "partial"));
  c(1, 2) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_WITH(check_cloud(c, "partial"), Catch::Contains("NaN"));
  c(1, 2) = std::numeric_limits<float>::infinity();
  CHECK_THROWS_AS(check_cloud(c, "partial"), Error);
}
