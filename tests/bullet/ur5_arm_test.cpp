// The simulated UR5 inside BulletWorld: its links follow the DH model, it stays out of view at
// home, respects its joint limits and really pushes objects.
#include <catch2/catch.hpp>

#include "fixtures.hpp"

#include <cmath>
#include <cstring>

#include "clutterest/core/random.hpp"
#include "clutterest_bullet/bullet_world.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest/objects/primitives.hpp"

using namespace clutterest;
using namespace clutterest::bullet;

namespace {

using clutterest_test::box_model;

}  // namespace

TEST_CASE("UR5 in Bullet: simulated link frames equal the DH forward kinematics", "[bullet][ur5]") {
  BulletWorld world;
  const Ur5Kinematics& kin = world.kinematics();
  const Pose3d base = world.settings().arm.base;
  Rng rng(1);
  for (int k = 0; k < 20; ++k) {
    Joints q;
    for (int i = 0; i < 6; ++i) q[i] = rng.uniform(-3.0, 3.0);
    world.teleport_arm(q);
    const auto f = kin.frames(q);
    for (int i = 0; i <= 6; ++i) {
      const Pose3d sim = world.arm_frame(i), dh = base * f[i];
      REQUIRE((sim.translation() - dh.translation()).norm() < 1e-5);
      REQUIRE((sim.linear() - dh.linear()).norm() < 1e-5);
    }
  }
}

TEST_CASE("UR5 in Bullet: home is out of the camera's view, motors hold it", "[bullet][ur5]") {
  BulletWorld world;
  CHECK_FALSE(world.arm_in_view());
  const Joints home = world.home_joints();
  CHECK((world.arm_joints() - home).norm() < 1e-6);  // float joint state
  CHECK((world.tool_tip_pose().translation() - world.settings().arm.home_tip).norm() < 1e-4);
  world.step(240);  // one second under gravity
  CHECK((world.arm_joints() - home).cwiseAbs().maxCoeff() < 2e-3);
  // The tool points down at home.
  CHECK(world.flange_pose().linear().col(2).z() == Approx(-1.0).margin(1e-3));
  // Reaching over the table centre the arm is in view.
  const Pose3d base = world.settings().arm.base;
  Pose3d over = Pose3d::Identity();
  over.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();  // tool down
  over.translation() = Eigen::Vector3d(0.0, 0.0, 0.3 + world.settings().arm.tool_length);
  const IkResult ik = world.kinematics().inverse(base.inverse() * over, home);
  REQUIRE(ik.ok);
  world.teleport_arm(ik.q);
  CHECK(world.arm_in_view());
  CHECK(world.move_home());
  CHECK_FALSE(world.arm_in_view());
}

TEST_CASE("UR5 in Bullet: joint limits (elbow +-pi, others +-2 pi) are enforced", "[bullet][ur5]") {
  BulletWorld world;
  const Ur5Kinematics& kin = world.kinematics();
  CHECK(kin.settings.upper[2] == Approx(kPi));
  CHECK(kin.settings.lower[0] == Approx(-2 * kPi));
  CHECK(kin.within_limits(world.home_joints()));
  CHECK_THROWS_AS(world.teleport_arm((Joints() << 0, 0, 3.5, 0, 0, 0).finished()), Error);
  CHECK_THROWS_AS(world.teleport_arm((Joints() << 6.5, 0, 0, 0, 0, 0).finished()), Error);
}

TEST_CASE("UR5 push: a lone box moves roughly the push distance along the push", "[bullet][ur5][push]") {
  BulletWorld world;
  const ObjectModel box = box_model(Vec3(0.08f, 0.08f, 0.08f), 0.3f);
  world.add_object(box, pose_from_xyz_yaw(Vec3(0.0f, 0.0f, 0.04f), 0.0f));
  world.settle(240);
  const Vec3 before = world.pose(0).translation();
  Push p;
  p.start = Vec3(-0.08f, 0.0f, 0.03f);  // 4 cm behind the box's back face
  p.direction = Vec3::UnitX();
  p.distance = 0.15f;
  const PushOutcome out = world.execute(p);
  INFO(out.message);
  REQUIRE(out.status == PushStatus::executed);
  CHECK(out.objects_off_table == 0);
  const Vec3 moved = world.pose(0).translation() - before;
  // The tool travels 0.15 m, of which the first ~0.04 m before contact: ~0.11 m of box motion.
  CHECK(moved.x() == Approx(0.11f).margin(0.03f));
  CHECK(std::abs(moved.y()) < 0.03f);
  CHECK_FALSE(world.arm_in_view());
  CHECK(world.kinematics().within_limits(world.arm_joints()));
  CHECK(world.last_push().steps > 0);
  CHECK(world.pushes_executed() == 1);
}

TEST_CASE("UR5 push: an object pushed over the edge is counted and marked", "[bullet][ur5][push]") {
  BulletWorld world;
  world.add_object(box_model(Vec3(0.06f, 0.06f, 0.06f), 0.2f), pose_from_xyz_yaw(Vec3(0.0f, -0.43f, 0.03f), 0.0f));
  world.settle(120);
  Push p;
  p.start = Vec3(0.0f, -0.36f, 0.03f);
  p.direction = -Vec3::UnitY();
  const PushOutcome out = world.execute(p);
  INFO(out.message);
  REQUIRE(out.status == PushStatus::executed);
  CHECK(out.objects_off_table == 1);
  CHECK(world.off_table(0));
  CHECK(world.on_table().empty());
}

TEST_CASE("UR5 push: unreachable and rejected pushes are outcomes, not crashes", "[bullet][ur5][push]") {
  BulletWorld world;
  Push p;
  p.start = Vec3(0.7f, 0.0f, 0.02f);
  CHECK(world.execute(p).status == PushStatus::rejected);
  // Straight under the base (the disk the wrist cannot reach, DESIGN: 0.11 m radius).
  const Vec3 base = world.settings().arm.base.translation().cast<float>();
  p.start = Vec3(base.x(), base.y(), 0.02f);
  p.direction = Vec3::UnitY();
  const PushOutcome out = world.execute(p);
  CHECK(out.status == PushStatus::unreachable);
  CHECK_FALSE(out.message.empty());
  CHECK(world.pushes_executed() == 0);
}

TEST_CASE("UR5 push: the same scene and push give the same trajectory", "[bullet][ur5][push]") {
  auto run = [] {
    BulletWorld world;
    world.add_object(box_model(Vec3(0.06f, 0.05f, 0.05f), 0.2f), pose_from_xyz_yaw(Vec3(0.1f, 0.1f, 0.03f), 0.4f));
    world.settle(120);
    Push p;
    p.start = Vec3(0.02f, 0.1f, 0.02f);
    p.direction = Vec3::UnitX();
    world.execute(p);
    return std::make_pair(world.last_push().tip_trajectory, world.pose(0));
  };
  const auto a = run(), b = run();
  REQUIRE(a.first.size() == b.first.size());
  REQUIRE(!a.first.empty());
  for (std::size_t i = 0; i < a.first.size(); ++i) REQUIRE(a.first[i] == b.first[i]);
  CHECK(std::memcmp(a.second.data(), b.second.data(), sizeof(float) * 16) == 0);
}

TEST_CASE("UR5 push: a box lying on the pushed box is woken and carried along", "[bullet][ur5][push]") {
  for (const bool freeze : {true, false}) {
    BulletWorld::Settings ws;
    ws.physics.freeze_at_rest = freeze;
    BulletWorld world(ws);
    world.add_object(box_model(Vec3(0.10f, 0.10f, 0.06f), 0.4f), pose_from_xyz_yaw(Vec3(0.0f, 0.0f, 0.03f), 0.0f));
    world.add_object(box_model(Vec3(0.05f, 0.05f, 0.04f), 0.1f), pose_from_xyz_yaw(Vec3(0.0f, 0.0f, 0.081f), 0.0f));
    REQUIRE(world.settle(480).settled);
    CHECK(world.num_frozen() == (freeze ? 2 : 0));
    const Vec3 bottom = world.pose(0).translation(), top = world.pose(1).translation();
    Push p;
    p.start = Vec3(-0.09f, 0.0f, 0.02f);  // 4 cm behind the bottom box, below the top one
    p.direction = Vec3::UnitX();
    p.distance = 0.12f;
    const PushOutcome out = world.execute(p);
    INFO("freeze " << freeze << ": " << out.message);
    REQUIRE(out.status == PushStatus::executed);
    const float moved_bottom = world.pose(0).translation().x() - bottom.x();
    const float moved_top = world.pose(1).translation().x() - top.x();
    CHECK(moved_bottom == Approx(0.08f).margin(0.03f));
    // Friction carries the top box with its support (frozen, it would hang in the air).
    CHECK(moved_top > 0.5f * moved_bottom);
    CHECK(world.pose(1).translation().z() > 0.07f);  // still on top
  }
}
