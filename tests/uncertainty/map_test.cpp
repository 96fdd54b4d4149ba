#include "clutterest/uncertainty/map.hpp"

#include <catch2/catch.hpp>

#include "clutterest/explore/scripted_world.hpp"

using namespace clutterest;

namespace {
ObjectEstimate object_with(const std::vector<Vec3>& pts, const std::vector<float>& fused, int id) {
  ObjectEstimate e;
  e.instance = id;
  e.shape.points.resize(3, static_cast<Eigen::Index>(pts.size()));
  e.fused.resize(static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    e.shape.points.col(static_cast<Eigen::Index>(i)) = pts[i];
    e.fused[static_cast<Eigen::Index>(i)] = fused[i];
  }
  e.shape.uncertainty = e.fused;
  e.partial = e.shape.points;
  return e;
}
}  // namespace

TEST_CASE("grid: pixel convention u along +x, v along -y", "[map]") {
  const MapGrid g;  // 500 x 500, 2 mm, [-0.5, 0.5]^2
  int u = -1, v = -1;
  REQUIRE(g.pixel(-0.5f, 0.5f, u, v));
  CHECK((u == 0 && v == 0));
  REQUIRE(g.pixel(0.0f, 0.0f, u, v));
  CHECK((u == 250 && v == 250));
  REQUIRE(g.pixel(-0.5f + 0.0031f, 0.5f - 0.0051f, u, v));
  CHECK((u == 1 && v == 2));
  REQUIRE(g.pixel(0.4999f, -0.4999f, u, v));
  CHECK((u == 499 && v == 499));
  CHECK_FALSE(g.pixel(0.5f, 0.0f, u, v));
  CHECK_FALSE(g.pixel(0.0f, -0.5f, u, v));
  CHECK_FALSE(g.pixel(-0.51f, 0.0f, u, v));
  CHECK((g.centre(0, 0) - Vec2(-0.499f, 0.499f)).norm() < 1e-6f);
  CHECK((g.centre(250, 250) - Vec2(0.001f, -0.001f)).norm() < 1e-6f);
  // centre -> pixel round trip.
  for (int k : {0, 17, 250, 499}) {
    const Vec2 c = g.centre(k, 499 - k);
    REQUIRE(g.pixel(c.x(), c.y(), u, v));
    CHECK((u == k && v == 499 - k));
  }
  CHECK(g.centre(3 * 500 + 7).isApprox(g.centre(7, 3)));
  MapGrid bad;
  bad.resolution = 0.0f;
  CHECK_THROWS_AS(bad.validate(), Error);
}

TEST_CASE("height map keeps the highest point and its label", "[map]") {
  MapBuilder b;
  Cloud pts(3, 4);
  pts.col(0) = Vec3(0.0005f, 0.0005f, 0.01f);
  pts.col(1) = Vec3(0.0015f, -0.0005f, 0.03f);  // same pixel (250, 250)
  pts.col(2) = Vec3(0.1f, 0.2f, 0.0f);
  pts.col(3) = Vec3(0.7f, 0.0f, 0.5f);  // off the grid
  const HeightMap m = b.heights(pts, {1, 2, 0, 1});
  CHECK(m.height(250, 250) == Approx(0.03f));
  CHECK(m.instance(250, 250) == 2);
  CHECK(m.height(300, 150) == Approx(0.0f));
  CHECK(m.instance(300, 150) == 0);
  CHECK_FALSE(m.observed(0, 0));
  CHECK_THROWS_AS(b.heights(pts, {1, 2}), Error);
}

TEST_CASE("uncertainty map projects known points to known pixels", "[map]") {
  MapBuilder b;
  b.settings.splat_radius = 0;
  b.settings.pixel = PixelRule::max;
  // Object 0: two points in pixel (250, 250), one in (260, 250); object 1: a point in (260, 250).
  const auto o0 = object_with({{0.0005f, -0.0005f, 0.0f}, {0.0015f, -0.0015f, 0.05f}, {0.0205f, -0.0005f, 0.0f}},
                              {0.2f, 0.4f, 0.1f}, 7);
  const auto o1 = object_with({{0.0215f, -0.0015f, 0.02f}}, {0.3f}, 9);
  // Observed: object 0 seen at both its pixels, object 1 not seen anywhere.
  HeightMap obs;
  obs.grid = b.settings.grid;
  obs.height = Image<float>(500, 500, 0.0f);
  obs.instance = Image<std::uint16_t>(500, 500, 0);
  obs.instance(250, 250) = 1;
  obs.instance(260, 250) = 1;
  const UncertaintyMap m = b.uncertainty({o0, o1}, obs);
  CHECK(m.uncertainty(250, 250) == Approx(0.4f));  // per pixel, the highest
  CHECK(m.owner(250, 250) == 1);
  // Pixel (260, 250): object 0 has 0.1 (seen); object 1 has 0.3 unseen -> 1 - 0.7 * 0.5 = 0.65.
  CHECK(m.uncertainty(260, 250) == Approx(0.65f));
  CHECK(m.owner(260, 250) == 2);
  CHECK(m.uncertainty(0, 0) == 0.0f);
  CHECK(m.owner(0, 0) == 0);
  REQUIRE(m.objects.size() == 2);
  const ObjectFootprint& f0 = m.objects[0];
  REQUIRE(f0.pixels.size() == 2);
  CHECK(f0.pixels[0] == 250 * 500 + 250);
  CHECK(f0.pixels[1] == 250 * 500 + 260);
  CHECK(f0.mean == Approx(0.25f));
  CHECK(f0.argmax == 250 * 500 + 250);
  CHECK(f0.argmin == 250 * 500 + 260);
  CHECK(f0.seen[0] == 1);
  CHECK(m.objects[1].mean == Approx(0.65f));
  CHECK(m.objects[1].seen[0] == 0);
  CHECK(m.object_means() == std::vector<float>{m.objects[0].mean, m.objects[1].mean});
  // The mean rule: pixel (250, 250) holds (0.2 + 0.4) / 2; object 0's mean is (0.3 + 0.1) / 2.
  b.settings.pixel = PixelRule::mean;
  const UncertaintyMap mm = b.uncertainty({o0, o1}, obs);
  CHECK(mm.uncertainty(250, 250) == Approx(0.3f));
  CHECK(mm.objects[0].mean == Approx(0.2f));
  CHECK(mm.uncertainty(260, 250) == Approx(0.65f));  // one point per object there: as before
  CHECK(mm.objects[1].mean == Approx(0.65f));
  b.settings.pixel = PixelRule::max;

  // Splatting: radius 1 marks the 3 x 3 neighbourhood.
  b.settings.splat_radius = 1;
  const UncertaintyMap s = b.uncertainty({o1}, obs);
  CHECK(s.objects[0].pixels.size() == 9);
  CHECK(s.owner(261, 251) == 1);
  CHECK(s.owner(262, 251) == 0);

  // An object without points has an empty footprint and counts as fully uncertain.
  ObjectEstimate none;
  const UncertaintyMap e = b.uncertainty({none}, obs);
  CHECK(e.objects[0].empty());
  CHECK(e.objects[0].mean == 1.0f);

  auto bad = o0;
  bad.fused.resize(2);
  CHECK_THROWS_AS(b.uncertainty({bad}, obs), Error);
  b.settings.unseen_raise = 2.0f;
  CHECK_THROWS_AS(b.uncertainty({o0}, obs), Error);
}

TEST_CASE("height map of an observation labels objects by estimate index", "[map]") {
  ScriptedWorld w({ScriptedObject::box({0.1f, 0.0f}, {0.06f, 0.04f, 0.05f}),
                   ScriptedObject::cylinder({-0.15f, 0.1f}, 0.06f, 0.1f)});
  const Observation obs = w.observe();
  // Estimates listed in reverse mask order: label k means estimates[k - 1].
  std::vector<ObjectEstimate> est(2);
  est[0].instance = 2;
  est[1].instance = 1;
  const HeightMap m = MapBuilder{}.heights(obs, est);
  int u = 0, v = 0;
  REQUIRE(m.grid.pixel(0.1f, 0.0f, u, v));
  CHECK(m.instance(u, v) == 2);
  CHECK(m.height(u, v) == Approx(0.05f).margin(1e-4));
  REQUIRE(m.grid.pixel(-0.15f, 0.1f, u, v));
  CHECK(m.instance(u, v) == 1);
  CHECK(m.height(u, v) == Approx(0.1f).margin(1e-4));
  REQUIRE(m.grid.pixel(0.3f, -0.3f, u, v));
  CHECK(m.instance(u, v) == 0);
  CHECK(m.height(u, v) == Approx(0.0f).margin(1e-4));
}

TEST_CASE("seen tolerance: a point within t pixels of its object's observed pixels counts as seen", "[map]") {
  MapBuilder b;
  b.settings.splat_radius = 0;
  HeightMap obs;
  obs.grid = b.settings.grid;
  obs.height = Image<float>(500, 500, 0.0f);
  obs.instance = Image<std::uint16_t>(500, 500, 0);
  for (int v = 245; v < 255; ++v)
    for (int u = 245; u < 255; ++u) obs.instance(u, v) = 1;  // object 1 seen on a 10 x 10 square
  // Points 1 and 3 pixels right of the square (pixels 255 and 257 of row 250), value 0.2.
  const Vec2 c1 = obs.grid.centre(255, 250), c3 = obs.grid.centre(257, 250);
  const auto o = object_with({{c1.x(), c1.y(), 0.0f}, {c3.x(), c3.y(), 0.0f}}, {0.2f, 0.2f}, 1);
  const float raised = 1.0f - 0.8f * 0.5f;  // the unseen-pixel rule
  for (int t : {0, 1, 2, 3}) {
    b.settings.seen_tolerance = t;
    const UncertaintyMap m = b.uncertainty({o}, obs);
    INFO("tolerance " << t);
    CHECK(m.uncertainty(255, 250) == Approx(t >= 1 ? 0.2f : raised));
    CHECK(m.uncertainty(257, 250) == Approx(t >= 3 ? 0.2f : raised));
  }
  // Another object's pixels never count: the same square labelled 2 leaves both raised.
  const auto other = object_with({{c1.x(), c1.y(), 0.0f}}, {0.2f}, 2);
  HeightMap obs2 = obs;
  for (auto& l : obs2.instance.data)
    if (l == 1) l = 2;
  b.settings.seen_tolerance = 3;
  CHECK(b.uncertainty({other}, obs2).uncertainty(255, 250) == Approx(raised));
  b.settings.seen_tolerance = -1;
  CHECK_THROWS_AS(b.uncertainty({o}, obs), Error);
}
