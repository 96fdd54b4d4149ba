#include "clutterest/explore/scripted_world.hpp"

#include <catch2/catch.hpp>

using namespace clutterest;

static_assert(World<ScriptedWorld>);

TEST_CASE("scripted world renders boxes and cylinders exactly", "[explorer]") {
  ScriptedWorld w(
      {ScriptedObject::box({0.0f, 0.0f}, {0.06f, 0.04f, 0.05f}), ScriptedObject::cylinder({0.2f, 0.2f}, 0.08f, 0.1f)});
  const Observation obs = w.observe();
  const Camera& cam = obs.camera;
  REQUIRE(obs.depth.width == 640);
  // Centre pixel: the box top, 1 m - 5 cm away.
  CHECK(obs.depth(320, 320) == Approx(0.95f).margin(1e-4));
  CHECK(obs.mask(320, 320) == 1);
  // The cylinder's axis projects to u = cx + fx * 0.2 / 0.9, v = cy - fy * 0.2 / 0.9.
  const int u = static_cast<int>(std::lround(cam.intrinsics.cx + cam.intrinsics.fx * 0.2f / 0.9f));
  const int v = static_cast<int>(std::lround(cam.intrinsics.cy - cam.intrinsics.fy * 0.2f / 0.9f));
  CHECK(obs.depth(u, v) == Approx(0.9f).margin(1e-4));
  CHECK(obs.mask(u, v) == 2);
  // Free table.
  CHECK(obs.depth(10, 600) == Approx(1.0f).margin(1e-4));
  CHECK(obs.mask(10, 600) == 0);
  // The box's +x wall is seen (perspective) from a pixel just beyond its top edge.
  const Vec3 wall = cam.camera_to_world.inverse() * Vec3(0.0301f, 0.0f, 0.01f);
  const Vec3 px = cam.project(wall);
  const int wu = static_cast<int>(std::lround(px.x())), wv = static_cast<int>(std::lround(px.y()));
  CHECK(obs.mask(wu, wv) == 1);
  // Unprojecting the depth recovers the world point.
  const Vec3 top = cam.camera_to_world * cam.unproject(320.0f, 320.0f, obs.depth(320, 320));
  CHECK(top.z() == Approx(0.05f).margin(1e-4));
}

TEST_CASE("scripted world pushes translate the first object touched", "[explorer]") {
  ScriptedWorld w({ScriptedObject::box({0.0f, 0.0f}, {0.04f, 0.04f, 0.05f}),
                   ScriptedObject::box({0.0f, 0.2f}, {0.04f, 0.04f, 0.05f})});
  Push p;
  p.start = Vec3(-0.1f, 0.0f, 0.02f);
  p.direction = Vec3::UnitX();
  p.distance = 0.15f;
  // Contact when the tip centre is 1 cm from the box's left face x = -0.02: after 7 cm.
  PushOutcome o = w.execute(p);
  CHECK(o.status == PushStatus::executed);
  CHECK(w.objects[0].centre.x() == Approx(0.08f).margin(0.0011f));
  CHECK(w.objects[1].centre.x() == 0.0f);
  // Descending onto an object is a collision; nothing moves.
  p.start = Vec3(0.0f, 0.2f, 0.02f);
  o = w.execute(p);
  CHECK(o.status == PushStatus::collision);
  CHECK(w.objects[1].centre.x() == 0.0f);
  // A push above the object passes over it.
  p.start = Vec3(-0.1f, 0.2f, 0.08f);
  o = w.execute(p);
  CHECK(o.message == "the push touched nothing");
  // Off the table.
  ScriptedWorld edge({ScriptedObject::box({0.45f, 0.0f}, {0.04f, 0.04f, 0.05f})});
  p.start = Vec3(0.4f, 0.0f, 0.02f);
  o = edge.execute(p);
  CHECK(o.objects_off_table == 1);
  CHECK(edge.objects.empty());
  CHECK(edge.pushes.size() == 1);
}

TEST_CASE("scripted world can shuffle mask ids", "[explorer]") {
  ScriptedWorld w({ScriptedObject::box({-0.2f, 0.0f}, {0.04f, 0.04f, 0.05f}),
                   ScriptedObject::box({0.0f, 0.0f}, {0.04f, 0.04f, 0.05f}),
                   ScriptedObject::box({0.2f, 0.0f}, {0.04f, 0.04f, 0.05f})});
  w.settings.shuffle_ids = true;
  w.settings.seed = 3;
  bool changed = false;
  std::uint16_t first = 0;
  for (int k = 0; k < 6; ++k) {
    const Observation o = w.observe();
    const std::uint16_t id = o.mask(320, 320);
    CHECK((id >= 1 && id <= 3));
    if (k == 0) first = id;
    changed = changed || id != first;
  }
  CHECK(changed);
}
