#include "clutterest_bullet/bullet_world.hpp"

#include <catch2/catch.hpp>

#include "fixtures.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "clutterest/core/parallel.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest/objects/primitives.hpp"

using namespace clutterest;
using namespace clutterest::bullet;

namespace {

using clutterest_test::box_model;

// The catalogue's smaller objects, concave ones (mug, bowl) included.
std::vector<ObjectModel> small_set() {
  const std::vector<ObjectModel> all = ycb_catalogue();
  std::vector<ObjectModel> out;
  for (const char* name : {"tuna_fish_can", "gelatin_box", "apple", "mug", "foam_brick", "bowl"}) {
    out.push_back(find_object(all, name));
  }
  return out;
}

BulletWorld::Settings no_arm() {
  BulletWorld::Settings s;
  s.with_arm = false;
  return s;
}

bool same_bits(const Pose& a, const Pose& b) { return std::memcmp(a.data(), b.data(), sizeof(float) * 16) == 0; }

}  // namespace

TEST_CASE("BulletWorld: a box dropped on the table comes to rest on it", "[bullet][world]") {
  BulletWorld world(no_arm());
  const ObjectModel box = box_model(Vec3(0.1f, 0.08f, 0.06f), 0.3f);
  world.add_object(box, pose_from_xyz_yaw(Vec3(0.1f, -0.05f, 0.05f), 0.3f));
  const SettleReport r = world.settle(600);
  CHECK(r.settled);
  const Pose p = world.pose(0);
  // Resting on its 0.06 m face: centre 0.03 m above the table (+ the 1 mm collision margin).
  CHECK(p.translation().z() == Approx(0.03f).margin(0.003f));
  CHECK(p.translation().x() == Approx(0.1f).margin(0.01f));
  CHECK(p.linear().col(2).z() == Approx(1.0f).margin(1e-3f));
  CHECK_FALSE(world.off_table(0));
}

TEST_CASE("BulletWorld: objects outside the workspace are marked off the table", "[bullet][world]") {
  BulletWorld world(no_arm());
  const ObjectModel box = box_model(Vec3(0.05f, 0.05f, 0.05f), 0.1f);
  world.add_object(box, pose_from_xyz_yaw(Vec3(0.0f, 0.0f, 0.03f), 0.0f));
  world.add_object(box, pose_from_xyz_yaw(Vec3(0.7f, 0.0f, 0.03f), 0.0f));  // beyond the edge
  world.settle(120);
  CHECK_FALSE(world.off_table(0));
  CHECK(world.off_table(1));
  CHECK(world.num_off_table() == 1);
  CHECK(world.on_table() == std::vector<int>{0});
}

TEST_CASE("BulletWorld: camera depth of a box at a known pose is analytic to 1 mm", "[bullet][world][camera]") {
  BulletWorld world(no_arm());
  const ObjectModel box = box_model(Vec3(0.10f, 0.08f, 0.06f), 0.3f);
  world.add_object(box, pose_from_xyz_yaw(Vec3(0.05f, 0.02f, 0.03f), 0.0f));
  const Observation obs = world.observe();
  const Camera& cam = obs.camera;
  REQUIRE(obs.depth.width == cam.intrinsics.width);
  // The box top (z = 0.06) seen from the camera 1 m above the table: depth 0.94 m.
  const Vec3 top_centre = cam.camera_to_world.inverse(Eigen::Isometry) * Vec3(0.05f, 0.02f, 0.06f);
  const Vec3 px = cam.project(top_centre);
  const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
  CHECK(obs.depth(u, v) == Approx(0.94f).margin(1e-3f));
  CHECK(obs.mask(u, v) == 1);
  // A table pixel: depth 1.0, background id 0.
  const Vec3 t = cam.project(cam.camera_to_world.inverse(Eigen::Isometry) * Vec3(-0.3f, -0.3f, 0.0f));
  CHECK(obs.depth(static_cast<int>(t.x()), static_cast<int>(t.y())) == Approx(1.0f).margin(1e-3f));
  CHECK(obs.mask(static_cast<int>(t.x()), static_cast<int>(t.y())) == 0);
  // Every box pixel lies on the top face.
  int n = 0;
  for (int vv = 0; vv < obs.depth.height; ++vv)
    for (int uu = 0; uu < obs.depth.width; ++uu)
      if (obs.mask(uu, vv) == 1) {
        ++n;
        REQUIRE(obs.depth(uu, vv) == Approx(0.94f).margin(1e-3f));
      }
  // 0.10 x 0.08 m at 600 / 0.94 px per metre.
  const double expected = (0.10 * 600 / 0.94) * (0.08 * 600 / 0.94);
  CHECK(n == Approx(expected).epsilon(0.05));
}

TEST_CASE("BulletWorld: masks separate two touching boxes", "[bullet][world][camera]") {
  BulletWorld world(no_arm());
  const ObjectModel box = box_model(Vec3(0.06f, 0.06f, 0.04f), 0.2f);
  world.add_object(box, pose_from_xyz_yaw(Vec3(-0.03f, 0.0f, 0.02f), 0.0f));
  world.add_object(box, pose_from_xyz_yaw(Vec3(0.03f, 0.0f, 0.02f), 0.0f));
  const Observation obs = world.observe();
  int n1 = 0, n2 = 0;
  for (int v = 0; v < obs.mask.height; ++v)
    for (int u = 0; u < obs.mask.width; ++u) {
      const auto id = obs.mask(u, v);
      if (id == 0) continue;
      const Vec3 p = obs.camera.camera_to_world * obs.camera.unproject(float(u), float(v), obs.depth(u, v));
      // id 1 left of the seam x = 0, id 2 right of it (to within a pixel, 1.6 mm).
      if (id == 1) {
        ++n1;
        REQUIRE(p.x() < 0.002f);
      } else {
        ++n2;
        REQUIRE(id == 2);
        REQUIRE(p.x() > -0.002f);
      }
    }
  CHECK(n1 > 1000);
  CHECK(n2 == Approx(n1).epsilon(0.05));
}

TEST_CASE("BulletWorld: depth noise is seeded", "[bullet][world][camera]") {
  BulletWorld::Settings s = no_arm();
  s.depth_noise = 0.002f;
  s.noise_seed = 7;
  BulletWorld a(s), b(s);
  const Observation oa = a.observe(), ob = b.observe();
  CHECK(oa.depth.data == ob.depth.data);
  double sum = 0, sum2 = 0;
  for (float d : oa.depth.data) {
    if (d <= 0) continue;
    sum += d - 1.0;
    sum2 += (d - 1.0) * (d - 1.0);
  }
  const double n =
      static_cast<double>(std::count_if(oa.depth.data.begin(), oa.depth.data.end(), [](float d) { return d > 0; }));
  CHECK(std::abs(sum / n) < 1e-4);
  CHECK(std::sqrt(sum2 / n) == Approx(0.002).epsilon(0.05));
  CHECK(a.observe().depth.data != oa.depth.data);  // the next frame draws new noise
}

TEST_CASE("BulletWorld: the same seed gives the same scene, bit for bit", "[bullet][world][clutter]") {
  const auto models = small_set();
  ClutterSettings c = ClutterSettings::with(6, 0.25);
  c.max_steps_per_drop = 60;  // short: determinism does not need a settled heap
  c.max_final_steps = 60;
  BulletWorld a(no_arm()), b(no_arm());
  const SceneReport ra = a.generate(models, c, 42);
  const SceneReport rb = b.generate(models, c, 42);
  REQUIRE(a.num_objects() == 6);
  CHECK(ra.model_indices == rb.model_indices);
  CHECK(ra.steps == rb.steps);
  for (int i = 0; i < 6; ++i) CHECK(same_bits(a.pose(i), b.pose(i)));
  // Regenerating in the same world reproduces it too.
  a.generate(models, c, 42);
  for (int i = 0; i < 6; ++i) CHECK(same_bits(a.pose(i), b.pose(i)));
  // Another seed, another scene.
  b.generate(models, c, 43);
  bool differ = false;
  for (int i = 0; i < 6; ++i) differ = differ || !same_bits(a.pose(i), b.pose(i));
  CHECK(differ);
}

TEST_CASE("BulletWorld: a settled heap is at rest on the table", "[bullet][world][clutter]") {
  const auto models = small_set();
  BulletWorld world(no_arm());
  const SceneReport r = world.generate(models, ClutterSettings::with(6, 0.25), 3);
  CHECK(r.settled);
  CHECK(r.message.empty());
  // Every model used before repeats.
  std::set<int> first(r.model_indices.begin(), r.model_indices.begin() + 6);
  CHECK(first.size() == 6);
  for (int i : world.on_table()) {
    const Pose p = world.pose(i);
    CHECK(std::abs(p.translation().x()) < 0.5f);
    CHECK(p.translation().z() > 0.0f);
    CHECK(p.translation().z() < 0.3f);
  }
  // Ground-truth meshes sit on or above the table.
  for (int i : world.on_table()) CHECK(world.world_mesh(i).vertices.row(2).minCoeff() > -0.003f);
  // Settling reports the step limit instead of failing.
  const SceneReport tight = world.generate(
      models,
      [] {
        ClutterSettings c = ClutterSettings::with(4, 0.25);
        c.max_steps_per_drop = 2;
        c.max_final_steps = 3;
        return c;
      }(),
      3);
  CHECK_FALSE(tight.settled);
  CHECK_FALSE(tight.message.empty());
}

TEST_CASE("BulletWorld: bad input is rejected with clear errors", "[bullet][world]") {
  BulletWorld world(no_arm());
  ObjectModel empty;
  empty.name = "nothing";
  CHECK_THROWS_WITH(world.add_object(empty, Pose::Identity()), Catch::Contains("nothing"));
  CHECK_THROWS_AS(world.generate({}, ClutterSettings{}, 1), Error);
  ClutterSettings bad;
  bad.num_objects = 0;
  CHECK_THROWS_AS(world.generate(small_set(), bad, 1), Error);
  Push p;
  p.direction = Vec3(1, 1, 0);  // not unit
  CHECK_THROWS_AS(world.execute(p), Error);
  p.direction = Vec3::UnitX();
  CHECK(world.execute(p).status == PushStatus::rejected);  // no arm
}

TEST_CASE("BulletWorld: concave objects collide as their convex parts, not their hull", "[bullet][world]") {
  const std::vector<ObjectModel> all = ycb_catalogue();
  const ObjectModel& bowl = find_object(all, "bowl");
  const ObjectModel& orange = find_object(all, "orange");
  REQUIRE(bowl.convex_parts.size() > 1);
  BulletWorld world(no_arm());
  const float bowl_h = bounds(bowl.mesh).sizes().z();
  world.add_object(bowl, pose_from_xyz_yaw(Vec3(0, 0, 0.5f * bowl_h + 0.001f), 0.0f));
  world.add_object(orange, pose_from_xyz_yaw(Vec3(0, 0, bowl_h + 0.05f), 0.0f));
  world.settle(480);
  // Inside the bowl the orange's centre is well below rim + radius (where a hull would hold it).
  const float r = 0.5f * bounds(orange.mesh).sizes().z();
  CHECK(world.pose(1).translation().z() < bowl_h + r - 0.015f);
  CHECK(world.pose(1).translation().head<2>().norm() < 0.03f);
}

TEST_CASE("BulletWorld: worlds on two threads reproduce the serial scenes", "[bullet][world][clutter]") {
  const auto models = small_set();
  ClutterSettings c = ClutterSettings::with(4, 0.25);
  c.max_steps_per_drop = 60;
  c.max_final_steps = 60;
  auto scene = [&](std::size_t i) {
    BulletWorld w(no_arm());
    w.generate(models, c, 100 + i);
    return w.poses();
  };
  std::vector<std::vector<Pose>> serial(2), threaded(2);
  for (std::size_t i = 0; i < 2; ++i) serial[i] = scene(i);
  parallel_for(2, 2, [&](std::size_t i) { threaded[i] = scene(i); });
  for (std::size_t i = 0; i < 2; ++i) {
    REQUIRE(serial[i].size() == threaded[i].size());
    for (std::size_t k = 0; k < serial[i].size(); ++k) CHECK(same_bits(serial[i][k], threaded[i][k]));
  }
}

TEST_CASE("BulletWorld: bin drops stack the objects, then the walls are gone", "[bullet][world][clutter]") {
  const auto models = small_set();
  ClutterSettings bin = ClutterSettings::bin(6, 0.14);
  ClutterSettings spread = ClutterSettings::spread(6, 0.5);
  BulletWorld a(no_arm()), b(no_arm());
  const SceneReport ra = a.generate(models, bin, 5);
  const SceneReport rb = b.generate(models, spread, 5);
  REQUIRE(a.num_objects() == 6);
  // The heap is tighter than the spread scene: a smaller median distance of the centres to the
  // heap's centre (the median: one can rolling away when the walls go does not make a heap wide).
  auto spread_of = [](const BulletWorld& w) {
    Vec3 c = Vec3::Zero();
    const std::vector<int> on = w.on_table();
    for (int i : on) c += w.pose(i).translation();
    c /= static_cast<float>(on.size());
    std::vector<float> d;
    for (int i : on) d.push_back((w.pose(i).translation() - c).head<2>().norm());
    std::sort(d.begin(), d.end());
    return 0.5f * (d[(d.size() - 1) / 2] + d[d.size() / 2]);
  };
  INFO("median distance to the centre: bin " << spread_of(a) << " m, spread " << spread_of(b) << " m");
  CHECK(spread_of(a) < spread_of(b));
  // Deterministic like every scene.
  BulletWorld c(no_arm());
  c.generate(models, bin, 5);
  for (int i = 0; i < 6; ++i) CHECK(same_bits(a.pose(i), c.pose(i)));
  // The walls are removed: a box released where a wall stood falls to the table.
  Pose where = Pose::Identity();
  where.translation() = Vec3(0.07f + 0.01f, 0.0f, 0.5f);  // inside the wall's footprint (0.07 .. 0.09 m)
  const int k = a.add_object(models.front(), where);
  a.settle(480);
  CHECK(a.world_mesh(k).vertices.row(2).maxCoeff() < 0.30f);  // the wall was 0.40 m high
  CHECK_THROWS_AS(a.generate(
                      models,
                      [] {
                        ClutterSettings s = ClutterSettings::bin(4, 0.2);
                        s.drop_height = -1.0;
                        return s;
                      }(),
                      1),
                  Error);
  CHECK_THROWS_AS(a.generate(
                      models,
                      [] {
                        ClutterSettings s = ClutterSettings::bin(4, 0.2);
                        s.wall_lowering_speed = -0.1;
                        return s;
                      }(),
                      1),
                  Error);
  CHECK(ClutterSettings::for_difficulty("hard").mode == DropMode::bin);
  CHECK(ClutterSettings::for_difficulty("sparse").mode == DropMode::spread);
  CHECK_THROWS_WITH(ClutterSettings::for_difficulty("dense"), Catch::Contains("expected one of easy, normal"));
  // Every listed name is known; the order is a seed contract (new names at the end).
  const std::vector<std::string> seeded = {"easy", "normal", "hard", "challenging", "sparse", "corner"};
  CHECK(ClutterSettings::difficulties() == seeded);
  for (const auto& name : ClutterSettings::difficulties()) CHECK_NOTHROW(ClutterSettings::for_difficulty(name));
  // The corner heap is the hard scene with its +x and +y walls kept.
  const ClutterSettings corner = ClutterSettings::for_difficulty("corner");
  CHECK(corner.kept_walls == 0x5u);
  CHECK(corner.num_objects == 20);
  CHECK(corner.region == ClutterSettings::hard().region);
  CHECK(ClutterSettings::hard().kept_walls == 0u);
}

TEST_CASE("BulletWorld: kept walls stay, hold the heap and are seen as table", "[bullet][world][clutter]") {
  const auto models = small_set();
  ClutterSettings bin = ClutterSettings::bin(6, 0.14);
  bin.kept_walls = 0x5;  // +x and +y
  bin.kept_wall_height = 0.08;
  BulletWorld a(no_arm()), b(no_arm());
  a.generate(models, bin, 5);
  b.generate(models, bin, 5);
  REQUIRE(a.num_objects() == 6);
  for (int i = 0; i < 6; ++i) CHECK(same_bits(a.pose(i), b.pose(i)));  // deterministic
  // No object passes through a kept wall (the +x wall fills x in [0.07, 0.09] m, y in [-0.09, 0.09],
  // z up to 0.08; the +y wall the same turned): no vertex lies inside one by more than 3 mm. Most
  // objects stay inside the walls' inner faces; the others fell over a wall.
  int inside = 0;
  for (int i : a.on_table()) {
    const TriangleMesh m = a.world_mesh(i);
    for (Eigen::Index v = 0; v < m.vertices.cols(); ++v) {
      const Vec3 p = m.vertices.col(v);
      const float t = 0.003f, top = static_cast<float>(bin.kept_wall_height);
      const bool in_wall_x = p.x() > 0.07f + t && p.x() < 0.09f - t && std::abs(p.y()) < 0.09f - t && p.z() < top - t;
      const bool in_wall_y = p.y() > 0.07f + t && p.y() < 0.09f - t && std::abs(p.x()) < 0.09f - t && p.z() < top - t;
      INFO("object " << i << " vertex " << v << " at " << p.transpose());
      CHECK_FALSE((in_wall_x || in_wall_y));
      if (in_wall_x || in_wall_y) break;
    }
    inside += m.vertices.row(0).maxCoeff() < 0.075f && m.vertices.row(1).maxCoeff() < 0.075f ? 1 : 0;
  }
  CHECK(2 * inside >= static_cast<int>(a.on_table().size()));
  // The camera sees the kept +x wall's top (mask 0, 0.08 m above the table) and no wall at -x.
  const Observation obs = a.observe();
  const Camera& cam = obs.camera;
  auto look = [&](const Vec3& world_point, float& depth, std::uint16_t& id) {
    const Vec3 pc = cam.camera_to_world.inverse() * world_point;
    const Vec3 px = cam.project(pc);
    const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
    REQUIRE(u >= 0);
    REQUIRE(v >= 0);
    REQUIRE(u < obs.depth.width);
    REQUIRE(v < obs.depth.height);
    depth = obs.depth(u, v);
    id = obs.mask(u, v);
    return pc.z();
  };
  float d = 0.0f;
  std::uint16_t id = 1;
  const float expected = look(Vec3(0.08f, -0.03f, 0.08f), d, id);  // the wall's top, mid-thickness
  CHECK(id == 0);
  CHECK(d == Approx(expected).margin(0.004));
  const float table = look(Vec3(-0.08f, -0.03f, 0.0f), d, id);  // where the -x wall stood
  if (id == 0) CHECK(d == Approx(table).margin(0.004));
  // Bad masks are refused.
  ClutterSettings bad = bin;
  bad.kept_walls = 16;
  CHECK_THROWS_WITH(a.generate(models, bad, 1), Catch::Contains("kept_walls"));
}

TEST_CASE("BulletWorld: sunk bin walls leave a deterministic heap and no walls", "[bullet][world][clutter]") {
  const auto models = small_set();
  ClutterSettings bin = ClutterSettings::bin(6, 0.14);
  bin.wall_lowering_speed = 0.1;
  BulletWorld a(no_arm()), b(no_arm()), c(no_arm());
  a.generate(models, bin, 5);
  b.generate(models, bin, 5);
  ClutterSettings at_once = bin;
  at_once.wall_lowering_speed = 0.0;
  c.generate(models, at_once, 5);
  REQUIRE(a.num_objects() == 6);
  bool differs = false;  // the sinking walls act on the heap: another heap than removing them at once
  for (int i = 0; i < 6; ++i) {
    CHECK(same_bits(a.pose(i), b.pose(i)));
    differs = differs || !same_bits(a.pose(i), c.pose(i));
  }
  CHECK(differs);
  // Nothing is left floating: every object on the table rests below the release height.
  for (int i : a.on_table()) CHECK(a.pose(i).translation().z() < 0.22f);
  // The walls are gone: a box released where a wall stood falls to the table.
  Pose where = Pose::Identity();
  where.translation() = Vec3(0.07f + 0.01f, 0.0f, 0.5f);
  const int k = a.add_object(models.front(), where);
  a.settle(480);
  CHECK(a.world_mesh(k).vertices.row(2).maxCoeff() < 0.30f);
}

TEST_CASE("BulletWorld: a frozen heap was at rest - thawed it stays where it lay", "[bullet][world][clutter]") {
  const auto models = small_set();
  for (const bool freeze : {true, false}) {
    BulletWorld::Settings ws = no_arm();
    ws.physics.freeze_at_rest = freeze;
    BulletWorld world(ws);
    const SceneReport r = world.generate(models, ClutterSettings::bin(10, 0.25), 11);
    REQUIRE(r.settled);
    const std::vector<int> on = world.on_table();
    CHECK(world.num_frozen() == (freeze ? static_cast<int>(on.size()) : 0));
    const std::vector<Pose> before = world.poses();
    world.wake_all();
    CHECK(world.num_frozen() == 0);
    world.step(240);  // 1 s with every object simulated
    float worst = 0.0f;
    for (int i : on) {
      const auto k = static_cast<std::size_t>(i);
      worst = std::max(worst, (world.pose(i).translation() - before[k].translation()).norm());
    }
    INFO("freeze " << freeze << ": largest motion " << worst << " m");
    CHECK(worst < 0.002f);  // nothing was frozen in mid-fall or mid-roll
  }
}
