#include "clutterest/uncertainty/map.hpp"

#include <catch2/catch.hpp>

#include <limits>

#include "clutterest/core/random.hpp"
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

namespace {
// The uncertainty map computed over the whole grid, object by object: the independent reference
// of MapBuilder::uncertainty's boxed, threaded splatting.
UncertaintyMap whole_grid_map(const MapBuilder::Settings& s, const std::vector<ObjectEstimate>& est,
                              const HeightMap& observed) {
  const MapGrid& g = s.grid;
  UncertaintyMap m;
  m.grid = g;
  m.uncertainty = Image<float>(g.width, g.height, 0.0f);
  m.owner = Image<std::uint16_t>(g.width, g.height, 0);
  for (std::size_t k = 0; k < est.size(); ++k) {
    const auto label = static_cast<std::uint16_t>(k + 1);
    Image<float> acc(g.width, g.height, 0.0f);
    Image<int> hits(g.width, g.height, 0);
    const ObjectEstimate& e = est[k];
    for (Eigen::Index i = 0; i < e.shape.points.cols(); ++i) {
      const Vec3 p = e.shape.points.col(i);
      const float f = e.fused[i];
      int u0 = 0, v0 = 0;
      if (!p.allFinite() || !std::isfinite(f) || !g.pixel(p.x(), p.y(), u0, v0)) continue;
      const float c = std::clamp(f, 0.0f, 1.0f);
      const float val = seen_near(observed.instance, u0, v0, label, s.seen_tolerance)
                            ? c
                            : 1.0f - (1.0f - c) * (1.0f - s.unseen_raise);
      for (int v = v0 - s.splat_radius; v <= v0 + s.splat_radius; ++v)
        for (int u = u0 - s.splat_radius; u <= u0 + s.splat_radius; ++u) {
          if (!acc.contains(u, v)) continue;
          acc(u, v) = s.pixel == PixelRule::mean ? acc(u, v) + val : std::max(acc(u, v), val);
          ++hits(u, v);
        }
    }
    ObjectFootprint fp;
    double sum = 0.0;
    for (int idx = 0; idx < g.size(); ++idx) {
      const int h = hits.data[static_cast<std::size_t>(idx)];
      if (h == 0) continue;
      const float a = acc.data[static_cast<std::size_t>(idx)];
      const float u = s.pixel == PixelRule::mean ? a / static_cast<float>(h) : a;
      fp.pixels.push_back(idx);
      fp.uncertainty.push_back(u);
      fp.seen.push_back(observed.instance.data[static_cast<std::size_t>(idx)] == label ? 1 : 0);
      sum += u;
      if (fp.argmax < 0 || u > fp.max) fp.max = u, fp.argmax = idx;
      if (fp.argmin < 0 || u < fp.min) fp.min = u, fp.argmin = idx;
      float& global = m.uncertainty.data[static_cast<std::size_t>(idx)];
      std::uint16_t& owner = m.owner.data[static_cast<std::size_t>(idx)];
      if (owner == 0 || u > global) global = u, owner = label;
    }
    if (!fp.pixels.empty()) fp.mean = static_cast<float>(sum / static_cast<double>(fp.pixels.size()));
    m.objects.push_back(fp);
  }
  return m;
}

bool same_map(const UncertaintyMap& a, const UncertaintyMap& b) {
  if (a.uncertainty.data != b.uncertainty.data || a.owner.data != b.owner.data || a.objects.size() != b.objects.size())
    return false;
  for (std::size_t k = 0; k < a.objects.size(); ++k) {
    const ObjectFootprint &x = a.objects[k], &y = b.objects[k];
    if (x.pixels != y.pixels || x.uncertainty != y.uncertainty || x.seen != y.seen || x.mean != y.mean ||
        x.max != y.max || x.min != y.min || x.argmax != y.argmax || x.argmin != y.argmin)
      return false;
  }
  return true;
}
}  // namespace

TEST_CASE("uncertainty map equals a whole-grid splat of random overlapping objects on any thread count", "[map]") {
  MapBuilder b;
  b.settings.grid.width = 120;
  b.settings.grid.height = 90;  // x in [-0.5, -0.26), y in (0.32, 0.5]
  const MapGrid& g = b.settings.grid;
  Rng rng(41);
  HeightMap observed;
  observed.grid = g;
  observed.height = Image<float>(g.width, g.height, 0.0f);
  observed.instance = Image<std::uint16_t>(g.width, g.height, 0);
  for (auto& l : observed.instance.data) l = static_cast<std::uint16_t>(rng() % 7);
  std::vector<ObjectEstimate> est;
  for (int k = 0; k < 7; ++k) {  // blobs that overlap each other and the grid's edges; one empty
    const int n = k == 3 ? 0 : 50 + 40 * k;
    std::vector<Vec3> pts;
    std::vector<float> fused;
    const float cx = static_cast<float>(rng.uniform(-0.52, -0.24)), cy = static_cast<float>(rng.uniform(0.30, 0.52));
    for (int i = 0; i < n; ++i) {
      pts.emplace_back(cx + static_cast<float>(rng.normal(0.0, 0.02)), cy + static_cast<float>(rng.normal(0.0, 0.02)),
                       0.05f);
      fused.push_back(static_cast<float>(rng.uniform(-0.1, 1.1)));  // clamped to [0, 1]
    }
    if (k == 5) pts[3].x() = std::numeric_limits<float>::quiet_NaN(), fused[7] = std::numeric_limits<float>::infinity();
    est.push_back(object_with(pts, fused, k + 1));
  }
  for (PixelRule rule : {PixelRule::mean, PixelRule::max})
    for (int r : {0, 1, 2})
      for (int tol : {0, 1}) {
        b.settings.pixel = rule;
        b.settings.splat_radius = r;
        b.settings.seen_tolerance = tol;
        const UncertaintyMap ref = whole_grid_map(b.settings, est, observed);
        REQUIRE(ref.objects[0].pixels.size() > 20);
        CHECK(ref.objects[3].pixels.empty());
        for (int threads : {1, 2, 3}) {
          INFO("rule " << static_cast<int>(rule) << ", radius " << r << ", tolerance " << tol << ", threads "
                       << threads);
          CHECK(same_map(b.uncertainty(est, observed, threads), ref));
        }
      }
}

TEST_CASE("height map of an observation equals the height map of its point cloud", "[map]") {
  ScriptedWorld w({ScriptedObject::box({0.1f, 0.0f}, {0.06f, 0.04f, 0.05f}),
                   ScriptedObject::cylinder({-0.15f, 0.1f}, 0.06f, 0.1f),
                   ScriptedObject::box({-0.12f, 0.08f}, {0.05f, 0.05f, 0.14f})});
  const Observation obs = w.observe();
  std::vector<ObjectEstimate> est(3);
  est[0].instance = 3, est[1].instance = 1, est[2].instance = 70000;  // mask 2 has no estimate
  const MapBuilder b;
  const HeightMap direct = b.heights(obs, est);
  // The same through depth_to_cloud and per-point labels.
  const Cloud all = depth_to_cloud(obs.depth, obs.camera);
  std::vector<std::uint16_t> labels;
  for (int v = 0; v < obs.depth.height; ++v)
    for (int u = 0; u < obs.depth.width; ++u) {
      const float d = obs.depth(u, v);
      if (!(d > 0.0f) || !std::isfinite(d)) continue;
      const std::uint16_t id = obs.mask(u, v);
      labels.push_back(id == 3 ? 1 : id == 1 ? 2 : 0);
    }
  const HeightMap via_cloud = b.heights(all, labels);
  std::size_t labelled[3] = {0, 0, 0};
  for (std::uint16_t l : direct.instance.data) ++labelled[std::min<int>(l, 2)];
  CHECK(labelled[1] > 100);
  CHECK(labelled[2] > 100);
  // The same labels and heights (NaN where nothing was seen).
  auto same = [](const HeightMap& x, const HeightMap& y) {
    if (x.instance.data != y.instance.data || x.height.data.size() != y.height.data.size()) return false;
    for (std::size_t i = 0; i < x.height.data.size(); ++i) {
      const float a = x.height.data[i], c = y.height.data[i];
      if (!((std::isnan(a) && std::isnan(c)) || a == c)) return false;
    }
    return true;
  };
  CHECK(same(direct, via_cloud));
  for (int threads : {2, 3, 0}) {  // unprojected on threads: the same map for any count
    INFO("threads " << threads);
    CHECK(same(b.heights(obs, est, threads), direct));
  }
}
