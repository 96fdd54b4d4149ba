#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "clutterest/sensing/sensor_model.hpp"

using namespace clutterest;

namespace {

// Camera-frame plane through (0, 0, z0) with normal (sin t, 0, cos t): exact depth per pixel,
// 0 where the ray misses it or the depth exceeds `far`.
DepthImage tilted_plane(const Camera& cam, double z0, double tilt, double far) {
  const auto& k = cam.intrinsics;
  DepthImage d(k.width, k.height, 0.0f);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const double nr = std::sin(tilt) * (u - k.cx) / k.fx + std::cos(tilt);
      const double z = nr > 0 ? z0 * std::cos(tilt) / nr : 0.0;
      d(u, v) = z > 0 && z <= far ? static_cast<float>(z) : 0.0f;
    }
  }
  return d;
}

double std_about(const DepthImage& d, double z) {
  double sum = 0.0;
  std::size_t n = 0;
  for (float x : d.data) {
    if (x > 0) {
      sum += (x - z) * (x - z);
      ++n;
    }
  }
  REQUIRE(n > 100000);
  return std::sqrt(sum / static_cast<double>(n));
}

// Only the effect under test.
SensorModel none() { return SensorModel::exact(); }

// A plane at 1 m with a box top at 0.9 m over pixels [200, 300) x [250, 350).
DepthImage box_on_plane(const Camera& cam) {
  DepthImage d(cam.intrinsics.width, cam.intrinsics.height, 1.0f);
  for (int v = 250; v < 350; ++v)
    for (int u = 200; u < 300; ++u) d(u, v) = 0.9f;
  return d;
}

bool in_box(int u, int v) { return u >= 200 && u < 300 && v >= 250 && v < 350; }

}  // namespace

TEST_CASE("SensorModel::exact returns its input bit for bit, hostile pixels included") {
  const Camera cam = Camera::top_down();
  DepthImage d(cam.intrinsics.width, cam.intrinsics.height, 0.0f);
  Rng rng(4);
  for (float& x : d.data) x = static_cast<float>(rng.uniform(0.2, 1.2));
  d(3, 4) = std::numeric_limits<float>::quiet_NaN();
  d(5, 6) = std::numeric_limits<float>::infinity();
  d(7, 8) = -1.0f;
  d(9, 9) = 0.0f;
  const DepthImage out = apply_sensor(d, cam, SensorModel::exact(), 1);
  REQUIRE(out.data.size() == d.data.size());
  CHECK(std::memcmp(out.data.data(), d.data.data(), d.data.size() * sizeof(float)) == 0);
}

TEST_CASE("SensorModel: the noise on a flat plane matches sigma(z) = z^2 sigma_d / (f b)") {
  const Camera cam = Camera::top_down();
  SensorModel m = none();
  m.disparity_sigma = 0.08;
  const double zs[2] = {0.6, 1.2};
  double measured[2];
  for (int i = 0; i < 2; ++i) {
    const DepthImage plane(cam.intrinsics.width, cam.intrinsics.height, static_cast<float>(zs[i]));
    measured[i] = std_about(apply_sensor(plane, cam, m, 11 + i), zs[i]);
    CHECK(measured[i] == Approx(m.depth_sigma(zs[i])).epsilon(0.02));
  }
  CHECK(m.depth_sigma(1.0) == Approx(0.08 / (424.0 * 0.05)));
  CHECK(measured[1] / measured[0] == Approx(4.0).epsilon(0.03));  // (1.2 / 0.6)^2
}

TEST_CASE("SensorModel: quantised depths are f b / (k step), spaced z^2 step / (f b)") {
  const Camera cam = Camera::top_down();
  SensorModel m = none();
  m.disparity_step = 0.25;
  const double fb = m.focal_px * m.baseline;
  DepthImage ramp(cam.intrinsics.width, cam.intrinsics.height, 0.0f);
  for (std::size_t i = 0; i < ramp.data.size(); ++i) {
    ramp.data[i] = static_cast<float>(0.5 + 1.0 * static_cast<double>(i) / static_cast<double>(ramp.data.size()));
  }
  const DepthImage out = apply_sensor(ramp, cam, m, 0);
  std::set<float> levels;
  for (std::size_t i = 0; i < out.data.size(); ++i) {
    const double k = std::round(fb / ramp.data[i] / 0.25);
    REQUIRE(out.data[i] == static_cast<float>(fb / (k * 0.25)));
    levels.insert(out.data[i]);
  }
  // Disparities 21.2 (z = 1) to 42.4 (z = 0.5) px: k from 85 to 170 (f b / 1.5 = 14.13 -> 57).
  CHECK(levels.size() == static_cast<std::size_t>(std::round(fb / 0.5 / 0.25) - std::round(fb / 1.5 / 0.25) + 1));
  // Neighbouring levels near 1 m and 0.5 m: the spacing grows as z^2.
  auto spacing_near = [&](double z) {
    const double k = std::round(fb / z / 0.25);
    return fb / ((k - 1) * 0.25) - fb / (k * 0.25);
  };
  CHECK(spacing_near(1.0) == Approx(m.depth_resolution(1.0)).epsilon(0.03));
  CHECK(spacing_near(1.0) / spacing_near(0.5) == Approx(4.0).epsilon(0.05));
}

TEST_CASE("SensorModel: a box on a plane shadows the table on the -u side only") {
  const Camera cam = Camera::top_down();
  const DepthImage d = box_on_plane(cam);
  SensorModel m = none();
  m.occlusion_shadow = true;
  const DepthImage out = apply_sensor(d, cam, m, 0);
  // Disparity step in camera pixels: fx b (1/0.9 - 1/1) = 3.33 -> 3 table pixels left of the box.
  for (int v = 0; v < d.height; ++v) {
    for (int u = 0; u < d.width; ++u) {
      const bool shadow = v >= 250 && v < 350 && u >= 197 && u < 200;
      INFO("pixel " << u << ", " << v);
      REQUIRE((out(u, v) == 0.0f) == shadow);
      if (!shadow) REQUIRE(out(u, v) == d(u, v));
    }
  }
}

TEST_CASE("SensorModel: the edge margin removes far-side pixels around the box, not the box") {
  const Camera cam = Camera::top_down();
  const DepthImage d = box_on_plane(cam);
  SensorModel m = none();
  m.edge_margin_px = 2;
  const DepthImage out = apply_sensor(d, cam, m, 0);
  for (int v = 0; v < d.height; ++v) {
    for (int u = 0; u < d.width; ++u) {
      const bool ring = !in_box(u, v) && u >= 198 && u < 302 && v >= 248 && v < 352;
      INFO("pixel " << u << ", " << v);
      REQUIRE((out(u, v) == 0.0f) == ring);
    }
  }
  // The D435 preset on the same scene: every lost pixel is a table pixel next to the box.
  const DepthImage real = apply_sensor(d, cam, SensorModel::realsense_d435(), 3);
  int lost = 0;
  for (int v = 0; v < d.height; ++v) {
    for (int u = 0; u < d.width; ++u) {
      if (real(u, v) > 0.0f) continue;
      ++lost;
      CHECK(!in_box(u, v));
      CHECK((u >= 197 && u < 302 && v >= 248 && v < 352));
    }
  }
  CHECK(lost == 104 * 104 - 100 * 100 + 100);  // the ring, and the shadow's column u = 197 beyond it
}

TEST_CASE("SensorModel: a plane tilted beyond the incidence limit loses its pixels, a flat one keeps them") {
  const Camera cam = Camera::top_down();
  SensorModel m = none();
  m.max_incidence_deg = 75.0;
  m.edge_threshold = 0.1;
  const auto& k = cam.intrinsics;
  for (double tilt_deg : {0.0, 30.0, 80.0}) {
    const double tilt = tilt_deg * 3.14159265358979323846 / 180.0;
    const DepthImage d = tilted_plane(cam, 1.0, tilt, 2.0);
    const DepthImage out = apply_sensor(d, cam, m, 0);
    int kept = 0, lost = 0;
    for (int v = 1; v + 1 < k.height; ++v) {
      for (int u = 1; u + 1 < k.width; ++u) {
        if (d(u, v) == 0.0f || d(u - 1, v) == 0.0f || d(u + 1, v) == 0.0f) continue;
        const Eigen::Vector3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
        const Eigen::Vector3d n(std::sin(tilt), 0.0, std::cos(tilt));
        const double incidence = std::acos(std::abs(n.dot(ray)) / ray.norm()) * 180.0 / 3.14159265358979323846;
        if (std::abs(incidence - 75.0) < 1.0) continue;
        INFO("tilt " << tilt_deg << " pixel " << u << ", " << v << " incidence " << incidence);
        REQUIRE((out(u, v) == 0.0f) == (incidence > 75.0));
        (incidence > 75.0 ? lost : kept) += 1;
      }
    }
    if (tilt_deg < 50) CHECK(lost == 0);
    if (tilt_deg > 50) {  // both sides of the limit occur on the 80 degree plane
      CHECK(lost > 50000);
      CHECK(kept > 10000);
    }
    CHECK(kept + lost > 100000);
  }
}

TEST_CASE("SensorModel: same seed, same image, another seed, another image") {
  const Camera cam = Camera::top_down();
  const DepthImage d = box_on_plane(cam);
  const SensorModel m = SensorModel::realsense_d435();
  const DepthImage a = apply_sensor(d, cam, m, 7), b = apply_sensor(d, cam, m, 7), c = apply_sensor(d, cam, m, 8);
  CHECK(a.data == b.data);
  int differ = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i) differ += a.data[i] != c.data[i] ? 1 : 0;
  CHECK(differ > static_cast<int>(a.data.size() / 2));
}

TEST_CASE("SensorModel: bad settings and sizes throw, hostile depth does not crash") {
  const Camera cam = Camera::top_down();
  const DepthImage d(cam.intrinsics.width, cam.intrinsics.height, 1.0f);
  SensorModel m = SensorModel::realsense_d435();
  m.disparity_sigma = -0.1;
  CHECK_THROWS_WITH(apply_sensor(d, cam, m, 0), Catch::Contains("disparity_sigma"));
  m = SensorModel::realsense_d435();
  m.baseline = 0.0;
  CHECK_THROWS_WITH(apply_sensor(d, cam, m, 0), Catch::Contains("baseline"));
  m = SensorModel::realsense_d435();
  m.max_incidence_deg = 120.0;
  CHECK_THROWS_WITH(apply_sensor(d, cam, m, 0), Catch::Contains("max_incidence_deg"));
  CHECK_THROWS_WITH(apply_sensor(DepthImage(10, 10, 1.0f), cam, SensorModel::realsense_d435(), 0),
                    Catch::Contains("does not match"));

  const DepthImage zero(cam.intrinsics.width, cam.intrinsics.height, 0.0f);
  const DepthImage z_out = apply_sensor(zero, cam, SensorModel::realsense_d435(), 0);
  CHECK(std::all_of(z_out.data.begin(), z_out.data.end(), [](float x) { return x == 0.0f; }));

  DepthImage bad = d;
  bad(100, 100) = std::numeric_limits<float>::quiet_NaN();
  bad(200, 100) = std::numeric_limits<float>::infinity();
  bad(300, 100) = -std::numeric_limits<float>::infinity();
  bad(400, 100) = -0.5f;
  const DepthImage out = apply_sensor(bad, cam, SensorModel::realsense_d435(), 0);
  int zeros = 0;
  for (float x : out.data) {
    REQUIRE(std::isfinite(x));
    REQUIRE(x >= 0.0f);
    zeros += x == 0.0f ? 1 : 0;
  }
  CHECK(zeros == 4);  // the four hostile pixels; their neighbours on the plane keep their depth
}
