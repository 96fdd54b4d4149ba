#include "clutterest/sensing/depth_completion.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/objects/primitives.hpp"
#include "clutterest/sensing/rasterizer.hpp"
#include "clutterest/sensing/sensor_model.hpp"

using namespace clutterest;

namespace {
// A plane seen by a pinhole camera: 1/z = a + b u + c v exactly.
float plane_depth(int u, int v) { return 1.0f / (1.1f + 0.0009f * u - 0.0006f * v); }

void plane_segment(DepthImage& d, InstanceMask& m, int w, int h, std::uint16_t id) {
  d = DepthImage(w, h, 0.0f);
  m = InstanceMask(w, h, id);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) d(u, v) = plane_depth(u, v);
}

// The free-space rule's 3 x 3 window at a pixel without a return, written out again: "free" when
// the window has returns and all of them lie beyond z by more than the margin.
bool in_front_of_observed(const DepthImage& observed, int u, int v, float z, float margin) {
  int seen = 0;
  for (int y = v - 1; y <= v + 1; ++y)
    for (int x = u - 1; x <= u + 1; ++x) {
      if (x < 0 || y < 0 || x >= observed.width || y >= observed.height) continue;
      const float d = observed(x, y);
      if (!(d > 0.0f) || !std::isfinite(d)) continue;
      if (z >= d - margin) return false;
      ++seen;
    }
  return seen > 0;
}

TriangleMesh placed(TriangleMesh m, float yaw, float tilt, const Vec3& t) {
  Pose p = Pose::Identity();
  p.linear() = (Eigen::AngleAxisf(yaw, Vec3::UnitZ()) * Eigen::AngleAxisf(tilt, Vec3::UnitX())).toRotationMatrix();
  p.translation() = t;
  return transformed(m, p);
}
}  // namespace

TEST_CASE("SegmentDepthCompletion fills a hole in a plane with the plane's own depth", "[sensing]") {
  DepthImage d;
  InstanceMask m;
  plane_segment(d, m, 30, 30, 4);
  const DepthImage truth = d;
  for (int v = 14; v <= 16; ++v)
    for (int u = 10; u <= 12; ++u) d(u, v) = 0.0f;  // 3 x 3 lost
  d(20, 20) = std::numeric_limits<float>::quiet_NaN();
  DepthCompletionStats st;
  SegmentDepthCompletion{}(d, m, &st);
  CHECK(st.lost == 10);
  CHECK(st.filled == 10);
  CHECK(st.claimed == 0);
  for (int v = 0; v < 30; ++v)
    for (int u = 0; u < 30; ++u) CHECK(d(u, v) == Approx(truth(u, v)).epsilon(1e-5));
  CHECK(m.data == InstanceMask(30, 30, 4).data);  // masks unchanged inside a segment
}

TEST_CASE("SegmentDepthCompletion: the result does not depend on the order of the pixels", "[sensing]") {
  DepthImage d;
  InstanceMask m;
  plane_segment(d, m, 24, 24, 1);
  for (int v = 4; v < 20; v += 3)
    for (int u = 3; u < 21; u += 2) d(u, v) = 0.0f;
  for (int u = 8; u < 16; ++u) d(u, 12) = 0.0f;  // a lost row
  DepthImage flipped(24, 24, 0.0f);
  InstanceMask mf = m;
  for (int v = 0; v < 24; ++v)
    for (int u = 0; u < 24; ++u) flipped(23 - u, v) = d(u, v);
  SegmentDepthCompletion c;
  c(d, m);
  c(flipped, mf);
  for (int v = 0; v < 24; ++v)
    for (int u = 0; u < 24; ++u) CHECK(flipped(23 - u, v) == Approx(d(u, v)).epsilon(1e-6));
}

TEST_CASE("SegmentDepthCompletion never continues a surface past its silhouette", "[sensing]") {
  // A top face at 0.9 m (id 1, left), a lost band, the table at 1.0 m (id 0, right): the band is
  // the object's wall turning away, or the table: the camera saw neither.
  DepthImage d(30, 20, 1.0f);
  InstanceMask m(30, 20, 0);
  for (int v = 0; v < 20; ++v)
    for (int u = 0; u < 15; ++u) d(u, v) = 0.9f, m(u, v) = 1;
  for (int v = 0; v < 20; ++v)
    for (int u = 13; u < 17; ++u) d(u, v) = 0.0f;  // lost: two object columns, two table columns
  DepthCompletionStats st;
  SegmentDepthCompletion c;
  c.band = 2;
  c(d, m, &st);
  CHECK(st.filled == 0);
  for (int v = 0; v < 20; ++v)
    for (int u = 13; u < 17; ++u) CHECK(d(u, v) == 0.0f);
}

TEST_CASE("SegmentDepthCompletion continues a surface under a nearer neighbour, never across it", "[sensing]") {
  // id 1 a plane on the left, id 2 nearer (0.8 m) on the right; the two columns of id 1 beside id 2
  // are lost (a stereo edge band on the far side of a depth step).
  DepthImage d;
  InstanceMask m;
  plane_segment(d, m, 30, 20, 1);
  const DepthImage truth = d;
  for (int v = 0; v < 20; ++v)
    for (int u = 18; u < 30; ++u) d(u, v) = 0.8f, m(u, v) = 2;
  for (int v = 0; v < 20; ++v) d(16, v) = d(17, v) = 0.0f;
  const DepthImage lost = d;
  SegmentDepthCompletion c;  // extend 1: one column past the object's own returns
  DepthCompletionStats st;
  c(d, m, &st);
  CHECK(st.filled == 20);
  for (int v = 0; v < 20; ++v) {
    CHECK(d(16, v) == Approx(truth(16, v)).epsilon(1e-4));
    CHECK(d(17, v) == 0.0f);
    CHECK(d(18, v) == 0.8f);  // the neighbour untouched
  }
  d = lost;
  c.extend = 2;
  c(d, m, &st);
  CHECK(st.filled == 40);
  for (int v = 0; v < 20; ++v) CHECK(d(17, v) == Approx(truth(17, v)).epsilon(1e-4));
}

TEST_CASE("SegmentDepthCompletion leaves a gap between two segments lost", "[sensing]") {
  // Two planes (ids 1 and 2) with a lost column between them outside both masks.
  DepthImage d;
  InstanceMask m;
  plane_segment(d, m, 31, 20, 1);
  for (int v = 0; v < 20; ++v) {
    for (int u = 16; u < 31; ++u) m(u, v) = 2;
    d(15, v) = 0.0f;
    m(15, v) = 0;
  }
  SegmentDepthCompletion c;
  c.band = 2;
  DepthCompletionStats st;
  c(d, m, &st);
  CHECK(st.lost == 0);  // no candidate: every gap pixel is beside both
  CHECK(st.between_objects == 20);
  CHECK(st.filled == 0);
  for (int v = 0; v < 20; ++v) CHECK((d(15, v) == 0.0f && m(15, v) == 0));
}

TEST_CASE(
    "SegmentDepthCompletion on a rendered heap with a D435's losses: close to the true depth, never in front of "
    "what the camera saw through",
    "[sensing]") {
  const Camera cam = Camera::top_down();
  const std::vector<TriangleMesh> meshes = {
      placed(make_box(Vec3(0.10f, 0.06f, 0.08f)), 0.3f, 0.0f, Vec3(0.0f, 0.0f, 0.04f)),
      placed(make_box(Vec3(0.06f, 0.06f, 0.12f)), 0.0f, 0.0f, Vec3(0.085f, 0.02f, 0.06f)),  // touching, taller
      placed(make_cylinder(0.03f, 0.12f), 0.7f, 1.5708f, Vec3(-0.12f, 0.05f, 0.03f)),       // on its side
      placed(make_cylinder(0.04f, 0.10f), 0.0f, 0.0f, Vec3(-0.05f, -0.12f, 0.05f)),
      placed(make_box(Vec3(0.08f, 0.08f, 0.03f)), 0.5f, 0.5f, Vec3(0.10f, -0.12f, 0.05f)),  // tilted
  };
  const RenderedFrame f = render(cam, meshes);
  int filled = 0;
  for (std::uint64_t seed : {1, 2, 3}) {
    const DepthImage observed = apply_sensor(f.depth, cam, SensorModel::realsense_d435(), seed);
    DepthImage d = observed;
    InstanceMask m = f.mask;
    DepthCompletionStats st;
    const SegmentDepthCompletion c;
    c(d, m, &st);
    CHECK(m.data == f.mask.data);
    int lost_object = 0;
    for (std::size_t i = 0; i < d.data.size(); ++i) {
      lost_object += f.mask.data[i] != 0 && !(observed.data[i] > 0.0f);
      if (observed.data[i] > 0.0f) {
        CHECK(d.data[i] == observed.data[i]);  // what the camera saw is kept
        continue;
      }
      if (!(d.data[i] > 0.0f)) continue;
      ++filled;
      const int u = static_cast<int>(i % static_cast<std::size_t>(d.width));
      const int v = static_cast<int>(i / static_cast<std::size_t>(d.width));
      INFO("seed " << seed << " pixel " << u << ", " << v);
      CHECK(f.mask.data[i] != 0);
      CHECK(std::abs(d.data[i] - f.depth.data[i]) < 0.006f);  // measured: at most 4.2 mm (noise level)
      CHECK_FALSE(in_front_of_observed(observed, u, v, d.data[i], c.margin));
    }
    CHECK(st.lost == lost_object);
    CHECK(st.filled + st.refused_fit + st.refused_free <= st.lost);
  }
  // Most of what a D435 loses on this heap are silhouettes (walls turning away, the far side of
  // depth steps over the table), which no plane of the seen surface continues into: a few fills.
  CHECK(filled >= 3);
}

TEST_CASE("SegmentDepthCompletion refuses bad settings and sizes, survives hostile depths", "[sensing]") {
  DepthImage d(10, 10, 1.0f);
  InstanceMask m(10, 10, 1);
  InstanceMask small(9, 10, 1);
  CHECK_THROWS_WITH(SegmentDepthCompletion{}(d, small), Catch::Contains("mask is 9 x 10, depth 10 x 10"));
  SegmentDepthCompletion c;
  c.radius = 0;
  CHECK_THROWS_AS(c(d, m), Error);
  c = SegmentDepthCompletion{};
  c.band = c.radius + 1;
  CHECK_THROWS_AS(c(d, m), Error);
  c = SegmentDepthCompletion{};
  c.min_support = 2;
  CHECK_THROWS_AS(c(d, m), Error);
  c = SegmentDepthCompletion{};
  c.max_residual = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(c(d, m), Error);
  c = SegmentDepthCompletion{};
  c.passes = 0;
  CHECK_THROWS_AS(c(d, m), Error);
  const float hostile[] = {std::numeric_limits<float>::quiet_NaN(),
                           std::numeric_limits<float>::infinity(),
                           -std::numeric_limits<float>::infinity(),
                           -1.0f,
                           0.0f,
                           1e30f,
                           1e-30f};
  for (int i = 0; i < 100; ++i) d.data[static_cast<std::size_t>(i)] = hostile[i % 7];
  const DepthImage before = d;
  CHECK_NOTHROW(SegmentDepthCompletion{}(d, m));
  for (std::size_t i = 0; i < d.data.size(); ++i) {
    const bool same = d.data[i] == before.data[i] || (std::isnan(d.data[i]) && std::isnan(before.data[i]));
    if (!same) CHECK((std::isfinite(d.data[i]) && d.data[i] > 0.0f));  // a fill is a real depth
  }
}
