#include "clutterest/sensing/depth_filter.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"

using namespace clutterest;

namespace {
// Left half id 1 at `left` m, right half id 2 at `right` m, a table row (id 0) at the bottom.
void two_segments(DepthImage& d, InstanceMask& m, float left, float right) {
  d = DepthImage(20, 12, 1.2f);
  m = InstanceMask(20, 12, 0);
  for (int v = 0; v < 10; ++v)
    for (int u = 0; u < 20; ++u) {
      m(u, v) = u < 10 ? 1 : 2;
      d(u, v) = u < 10 ? left : right;
    }
}
}  // namespace

TEST_CASE("SegmentDepthFilter never mixes the depth of two instances or of the table", "[sensing]") {
  DepthImage d;
  InstanceMask m;
  two_segments(d, m, 1.0f, 1.005f);  // within the step gate: only the masks keep them apart
  const DepthImage out = SegmentDepthFilter{}(d, m);
  for (int v = 0; v < 12; ++v)
    for (int u = 0; u < 20; ++u) CHECK(out(u, v) == d(u, v));
}

TEST_CASE("SegmentDepthFilter averages the noise of a flat instance away", "[sensing]") {
  DepthImage d(60, 60, 0.0f);
  const InstanceMask m(60, 60, 3);
  Rng rng(5);
  const double sigma = 0.004;
  for (float& z : d.data) z = static_cast<float>(0.9 + sigma * rng.normal());
  SegmentDepthFilter f;
  f.max_step = 0.05f;  // wider than the noise: the plain window mean
  const DepthImage out = f(d, m);
  // Interior pixels: the mean of 81 samples, by brute force, and a spread near sigma / 9.
  double sq = 0.0;
  int n = 0;
  for (int v = 4; v < 56; ++v)
    for (int u = 4; u < 56; ++u) {
      double mean = 0.0;
      for (int y = v - 4; y <= v + 4; ++y)
        for (int x = u - 4; x <= u + 4; ++x) mean += d(x, y);
      mean /= 81.0;
      CHECK(std::abs(out(u, v) - mean) < 1e-6);
      sq += (out(u, v) - 0.9) * (out(u, v) - 0.9);
      ++n;
    }
  const double spread = std::sqrt(sq / n);
  CHECK(spread < sigma / 6);
  CHECK(spread > sigma / 14);
}

TEST_CASE("SegmentDepthFilter keeps a depth edge inside an instance and skips invalid depths", "[sensing]") {
  DepthImage d;
  InstanceMask m;
  two_segments(d, m, 1.0f, 0.97f);
  for (int v = 0; v < 10; ++v)
    for (int u = 10; u < 20; ++u) m(u, v) = 1;  // one instance with a 3 cm step
  d(3, 3) = std::numeric_limits<float>::quiet_NaN();
  d(4, 4) = 0.0f;  // no return
  const DepthImage out = SegmentDepthFilter{}(d, m);
  for (int v = 0; v < 12; ++v)
    for (int u = 0; u < 20; ++u) {
      if (u == 3 && v == 3) {
        CHECK(std::isnan(out(u, v)));
      } else {
        CHECK(out(u, v) == d(u, v));
      }
    }
}

TEST_CASE("SegmentDepthFilter rejects bad settings and mismatched images", "[sensing]") {
  const DepthImage d(4, 4, 1.0f);
  CHECK_THROWS_AS(SegmentDepthFilter{}(d, InstanceMask(4, 5, 1)), Error);
  SegmentDepthFilter f;
  f.radius = -1;
  CHECK_THROWS_AS(f(d, InstanceMask(4, 4, 1)), Error);
  f.radius = 2;
  f.max_step = 0.0f;
  CHECK_THROWS_AS(f(d, InstanceMask(4, 4, 1)), Error);
  f.max_step = 0.01f;
  CHECK(f(d, InstanceMask(4, 4, 1)).data == d.data);
}
