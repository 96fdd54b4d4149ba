#include <catch2/catch.hpp>

#include "clutterest/core/random.hpp"
#include "clutterest/geometry/mesh_distance.hpp"
#include "test_meshes.hpp"

using namespace clutterest;

TEST_CASE("closest point on a triangle covers every Voronoi region") {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  CHECK((closest_point_on_triangle(Vec3(0.2f, 0.2f, 0.5f), a, b, c) - Vec3(0.2f, 0.2f, 0)).norm() < 1e-6f);
  CHECK((closest_point_on_triangle(Vec3(-1, -1, 0), a, b, c) - a).norm() < 1e-6f);
  CHECK((closest_point_on_triangle(Vec3(2, -1, 0), a, b, c) - b).norm() < 1e-6f);
  CHECK((closest_point_on_triangle(Vec3(-1, 2, 0), a, b, c) - c).norm() < 1e-6f);
  CHECK((closest_point_on_triangle(Vec3(0.5f, -1, 0), a, b, c) - Vec3(0.5f, 0, 0)).norm() < 1e-6f);
  CHECK((closest_point_on_triangle(Vec3(-1, 0.5f, 0), a, b, c) - Vec3(0, 0.5f, 0)).norm() < 1e-6f);
  CHECK((closest_point_on_triangle(Vec3(1, 1, 0), a, b, c) - Vec3(0.5f, 0.5f, 0)).norm() < 1e-6f);
}

TEST_CASE("distance to a box is the analytic box distance") {
  const TriangleMesh box = test::box_mesh(Vec3(-0.1f, -0.2f, 0), Vec3(0.1f, 0.2f, 0.3f));
  // Outside: distance to the box; inside: distance to the nearest face.
  auto analytic = [](const Vec3& p) {
    const Vec3 lo(-0.1f, -0.2f, 0), hi(0.1f, 0.2f, 0.3f);
    const Vec3 q = p.cwiseMax(lo).cwiseMin(hi);
    if ((q - p).norm() > 0) return (q - p).norm();
    const Vec3 dl = p - lo, dh = hi - p;
    return std::min(dl.minCoeff(), dh.minCoeff());
  };
  Rng rng(3);
  for (int i = 0; i < 300; ++i) {
    const Vec3 p(float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-0.4, 0.4)), float(rng.uniform(-0.2, 0.5)));
    REQUIRE(point_mesh_distance_brute_force(box, p) == Approx(analytic(p)).margin(1e-6));
  }
}

TEST_CASE("the grid query equals brute force below its radius") {
  const TriangleMesh s = test::sphere_mesh(Vec3(0.05f, 0, 0.1f), 0.08f, 12, 24);
  const float radius = 0.01f;
  const MeshDistanceGrid grid(s, radius);
  Rng rng(11);
  int near = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 p(float(rng.uniform(-0.05, 0.15)), float(rng.uniform(-0.1, 0.1)), float(rng.uniform(0.0, 0.2)));
    const float ref = point_mesh_distance_brute_force(s, p);
    const float d = grid.distance(p);
    if (ref < radius) {
      ++near;
      REQUIRE(d == Approx(ref).margin(1e-7));
    } else {
      REQUIRE(d >= radius);
    }
  }
  CHECK(near > 50);
  CHECK(std::isinf(grid.distance(Vec3(5, 5, 5))));
}

TEST_CASE("mesh distance grid rejects bad input") {
  const TriangleMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  CHECK_THROWS_AS(MeshDistanceGrid(box, 0.0f), Error);
  CHECK_THROWS_AS(MeshDistanceGrid(TriangleMesh{}, 0.1f), Error);
}
