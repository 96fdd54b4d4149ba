#include <catch2/catch.hpp>

#include <cmath>

#include "clutterest/geometry/mesh_topology.hpp"
#include "clutterest/objects/primitives.hpp"

using namespace clutterest;

namespace {
constexpr double kPi = 3.14159265358979323846;
// Area of a regular n-gon inscribed in a circle of radius r.
double ngon_area(double r, int n) { return 0.5 * n * r * r * std::sin(2.0 * kPi / n); }

void check_closed_outward(const TriangleMesh& m) {
  INFO("faces " << m.num_faces());
  REQUIRE(is_watertight(m));
  REQUIRE(signed_volume(m) > 0.0);
}
}  // namespace

TEST_CASE("make_box: exact volume, bounds and area") {
  const TriangleMesh b = make_box(Vec3(0.2f, 0.1f, 0.05f));
  check_closed_outward(b);
  CHECK(signed_volume(b) == Approx(0.2 * 0.1 * 0.05).epsilon(1e-6));
  CHECK(surface_area(b) == Approx(2 * (0.02 + 0.01 + 0.005)).epsilon(1e-6));
  CHECK(bounds(b).min().isApprox(Vec3(-0.1f, -0.05f, -0.025f)));
  CHECK(bounds(b).max().isApprox(Vec3(0.1f, 0.05f, 0.025f)));
  CHECK_THROWS_AS(make_box(Vec3(0.1f, 0.0f, 0.1f)), Error);
}

TEST_CASE("make_cylinder: volume of the inscribed prism, exact bounds") {
  for (int n : {8, 24, 48}) {
    const TriangleMesh c = make_cylinder(0.05f, 0.1f, n);
    check_closed_outward(c);
    CHECK(signed_volume(c) == Approx(ngon_area(0.05, n) * 0.1).epsilon(1e-5));
    CHECK(c.num_faces() == 4 * n);
    const Eigen::AlignedBox3f bb = bounds(c);
    CHECK(bb.max().x() == Approx(0.05f));
    CHECK(bb.max().y() == Approx(0.05f));
    CHECK(bb.min().z() == Approx(-0.05f));
    CHECK(bb.max().z() == Approx(0.05f));
  }
  CHECK_THROWS_AS(make_cylinder(0.05f, 0.1f, 2), Error);
}

TEST_CASE("make_revolved: a hollow can (profile around the wall) is closed and hollow") {
  const float R = 0.04f, H = 0.1f, t = 0.005f;
  const TriangleMesh cup =
      make_revolved({Vec2(0, 0), Vec2(R, 0), Vec2(R, H), Vec2(R - t, H), Vec2(R - t, t), Vec2(0, t)}, 32);
  check_closed_outward(cup);
  // Volume = outer prism minus the cavity prism.
  const double expected = ngon_area(R, 32) * H - ngon_area(R - t, 32) * (H - t);
  CHECK(signed_volume(cup) == Approx(expected).epsilon(1e-5));
}

TEST_CASE("make_ellipsoid / make_sphere: closed, exact extremes, volume close to analytic") {
  const TriangleMesh e = make_ellipsoid(Vec3(0.03f, 0.02f, 0.04f), 64, 32);
  check_closed_outward(e);
  const Eigen::AlignedBox3f bb = bounds(e);
  CHECK((bb.sizes() - Vec3(0.06f, 0.04f, 0.08f)).norm() < 1e-6f);
  const double analytic = 4.0 / 3.0 * kPi * 0.03 * 0.02 * 0.04;
  CHECK(signed_volume(e) == Approx(analytic).epsilon(0.01));
  CHECK(signed_volume(e) < analytic);  // inscribed polyhedron
  check_closed_outward(make_sphere(1.0f, 8, 4));
}

TEST_CASE("make_loft: superellipse sections and poles") {
  const TriangleMesh box_like = make_loft({{0.0f, 0.05f, 0.03f, 8.0f}, {0.1f, 0.05f, 0.03f, 8.0f}}, 64);
  check_closed_outward(box_like);
  // A superellipse of high exponent approaches its rectangle (0.1 x 0.06 x 0.1).
  CHECK(signed_volume(box_like) == Approx(0.1 * 0.06 * 0.1).epsilon(0.08));
  const TriangleMesh cone = make_loft({{0.0f, 0.05f, 0.05f}, {0.1f, 0.0f, 0.0f}}, 48);
  check_closed_outward(cone);
  CHECK(signed_volume(cone) == Approx(ngon_area(0.05, 48) * 0.1 / 3.0).epsilon(1e-5));
  CHECK_THROWS_AS(make_loft({{0.0f, 0.05f, 0.05f}}, 8), Error);
  CHECK_THROWS_AS(make_loft({{0.0f, 0.05f, 0.05f}, {0.1f, 0.0f, 0.0f}, {0.2f, 0.05f, 0.05f}}, 8), Error);
}

TEST_CASE("make_swept_tube: straight tube = prism, curved tube closed, pointed ends") {
  const TriangleMesh straight =
      make_swept_tube({Vec3(0, 0, 0), Vec3(0.05f, 0, 0), Vec3(0.1f, 0, 0)}, {0.01f, 0.01f, 0.01f}, 16);
  check_closed_outward(straight);
  CHECK(signed_volume(straight) == Approx(ngon_area(0.01, 16) * 0.1).epsilon(1e-5));

  std::vector<Vec3> arc;
  std::vector<float> radii;
  for (int i = 0; i <= 20; ++i) {
    const double a = kPi * i / 20;
    arc.emplace_back(static_cast<float>(0.1 * std::cos(a)), static_cast<float>(0.1 * std::sin(a)), 0.0f);
    radii.push_back(i == 0 || i == 20 ? 0.0f : 0.01f);
  }
  const TriangleMesh curved = make_swept_tube(arc, radii, 16);
  check_closed_outward(curved);
  // Pappus: about pi r^2 * (arc length), less the pointed ends.
  const double pappus = ngon_area(0.01, 16) * kPi * 0.1;
  CHECK(signed_volume(curved) < pappus);
  CHECK(signed_volume(curved) > 0.85 * pappus);
  CHECK_THROWS_AS(make_swept_tube({Vec3(0, 0, 0), Vec3(0, 0, 0)}, {0.01f, 0.01f}), Error);
  CHECK_THROWS_AS(make_swept_tube({Vec3(0, 0, 0), Vec3(1, 0, 0)}, {0.01f}), Error);
}
