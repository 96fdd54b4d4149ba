#include <catch2/catch.hpp>

#include <cmath>

#include "clutterest/core/random.hpp"
#include "clutterest/geometry/convex_hull.hpp"
#include "clutterest/geometry/mesh_topology.hpp"
#include "clutterest/objects/primitives.hpp"

using namespace clutterest;

namespace {

Cloud random_points(int n, std::uint64_t seed, float lo, float hi) {
  Rng rng(seed);
  Cloud c(3, n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) c(k, i) = static_cast<float>(rng.uniform(lo, hi));
  }
  return c;
}

// Brute-force hull properties: every input point lies on the inner side of every face plane, and
// every face plane is supporting (its three vertices are input points, by construction).
void check_hull_of(const Cloud& pts, const TriangleMesh& hull, double tol) {
  REQUIRE(is_watertight(hull));
  REQUIRE(signed_volume(hull) > 0.0);
  for (Eigen::Index f = 0; f < hull.num_faces(); ++f) {
    const Eigen::Vector3d a = hull.vertices.col(hull.faces(0, f)).cast<double>();
    const Eigen::Vector3d b = hull.vertices.col(hull.faces(1, f)).cast<double>();
    const Eigen::Vector3d c = hull.vertices.col(hull.faces(2, f)).cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    for (Eigen::Index i = 0; i < pts.cols(); ++i) {
      REQUIRE(n.dot(pts.col(i).cast<double>() - a) <= tol);
    }
  }
}

}  // namespace

TEST_CASE("convex_hull of a cube's corners plus interior points is the cube") {
  Cloud pts = random_points(200, 7, 0.05f, 0.95f);
  Cloud all(3, 208);
  all.leftCols(200) = pts;
  for (int i = 0; i < 8; ++i) all.col(200 + i) = Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const TriangleMesh hull = convex_hull(all);
  CHECK(hull.num_vertices() == 8);
  CHECK(hull.num_faces() == 12);
  CHECK(signed_volume(hull) == Approx(1.0).margin(1e-9));
  check_hull_of(all, hull, 1e-9);
}

TEST_CASE("convex_hull of random points contains them all (brute force)") {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Cloud pts = random_points(500, seed, -1.0f, 1.0f);
    check_hull_of(pts, convex_hull(pts), 1e-9);
  }
}

TEST_CASE("convex_hull of points on a sphere has the sphere mesh's volume") {
  const TriangleMesh sphere = make_sphere(0.05f, 32, 16);
  const TriangleMesh hull = convex_hull(sphere);
  CHECK(hull.num_vertices() == sphere.num_vertices());
  CHECK(signed_volume(hull) == Approx(signed_volume(sphere)).epsilon(1e-6));
  check_hull_of(sphere.vertices, hull, 1e-9);
}

TEST_CASE("convex_hull handles many coplanar points (cylinder caps, boxes)") {
  const TriangleMesh cyl = make_cylinder(0.03f, 0.1f, 64);
  const TriangleMesh hull = convex_hull(cyl);
  CHECK(signed_volume(hull) == Approx(signed_volume(cyl)).epsilon(1e-6));
  check_hull_of(cyl.vertices, hull, 1e-9);
  // A grid of points on the faces of a box.
  Cloud grid(3, 6 * 11 * 11);
  Eigen::Index k = 0;
  for (int face = 0; face < 6; ++face) {
    for (int i = 0; i <= 10; ++i) {
      for (int j = 0; j <= 10; ++j) {
        Vec3 p;
        const int axis = face / 2;
        p[axis] = (face % 2) ? 1.0f : 0.0f;
        p[(axis + 1) % 3] = 0.1f * i;
        p[(axis + 2) % 3] = 0.1f * j;
        grid.col(k++) = p;
      }
    }
  }
  const TriangleMesh box = convex_hull(grid);
  CHECK(signed_volume(box) == Approx(1.0).margin(1e-6));
  check_hull_of(grid, box, 1e-7);
}

TEST_CASE("convex_hull rejects degenerate input") {
  CHECK_THROWS_AS(convex_hull(Cloud(3, 3)), Error);
  Cloud flat = random_points(50, 4, 0.0f, 1.0f);
  flat.row(2).setZero();
  CHECK_THROWS_WITH(convex_hull(flat), Catch::Contains("coplanar"));
  Cloud line(3, 10);
  for (int i = 0; i < 10; ++i) line.col(i) = Vec3(i, 2.0f * i, 0.0f);
  CHECK_THROWS_WITH(convex_hull(line), Catch::Contains("collinear"));
  Cloud bad = random_points(10, 5, 0.0f, 1.0f);
  bad(0, 3) = std::nanf("");
  CHECK_THROWS_AS(convex_hull(bad), Error);
}
