#include <catch2/catch.hpp>

#include "clutterest/core/random.hpp"
#include "clutterest/sensing/camera.hpp"

using namespace clutterest;

TEST_CASE("Camera: project and unproject are inverse") {
  const Camera cam = Camera::top_down();
  Rng rng(3);
  for (int i = 0; i < 100; ++i) {
    const Vec3 p(static_cast<float>(rng.uniform(-0.3, 0.3)), static_cast<float>(rng.uniform(-0.3, 0.3)),
                 static_cast<float>(rng.uniform(0.2, 1.5)));
    const Vec3 uvd = cam.project(p);
    CHECK((cam.unproject(uvd.x(), uvd.y(), uvd.z()) - p).norm() < 1e-6f);
    const Vec3 q = cam.unproject(uvd.x(), uvd.y(), uvd.z());
    CHECK((cam.project(q) - uvd).norm() < 1e-3f);
  }
}

TEST_CASE("Camera::top_down: the principal point looks at the table centre, image y is world -y") {
  const Camera cam = Camera::top_down(1.0f);
  const Pose world_to_camera = cam.camera_to_world.inverse(Eigen::Isometry);
  const Vec3 centre = cam.project(world_to_camera * Vec3(0, 0, 0));
  CHECK(centre.x() == Approx(cam.intrinsics.cx));
  CHECK(centre.y() == Approx(cam.intrinsics.cy));
  CHECK(centre.z() == Approx(1.0f));
  const Vec3 px = cam.project(world_to_camera * Vec3(0.1f, 0.2f, 0.0f));
  CHECK(px.x() == Approx(cam.intrinsics.cx + 60.0f));  // fx * 0.1 / 1.0
  CHECK(px.y() == Approx(cam.intrinsics.cy - 120.0f));
}

TEST_CASE("depth_to_cloud of a constant depth image is the table plane") {
  const Camera cam = Camera::top_down(1.0f);
  DepthImage depth(cam.intrinsics.width, cam.intrinsics.height, 1.0f);
  depth(0, 0) = 0.0f;
  const Cloud c = depth_to_cloud(depth, cam);
  CHECK(c.cols() == depth.width * depth.height - 1);
  CHECK(c.row(2).cwiseAbs().maxCoeff() < 1e-6f);
  InstanceMask mask(depth.width, depth.height, 0);
  mask(5, 7) = 3;
  const Cloud one = depth_to_cloud(depth, cam, &mask, 3);
  REQUIRE(one.cols() == 1);
  const Vec3 expected = cam.camera_to_world * cam.unproject(5.0f, 7.0f, 1.0f);
  CHECK((one.col(0) - expected).norm() < 1e-6f);
  CHECK_THROWS_AS(depth_to_cloud(DepthImage(3, 3, 1.0f), cam), Error);
}
