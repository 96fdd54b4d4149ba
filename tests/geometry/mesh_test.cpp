#include "clutterest/geometry/mesh.hpp"

#include <catch2/catch.hpp>

#include <cmath>

#include "test_meshes.hpp"

using namespace clutterest;
using clutterest::test::box_mesh;
using clutterest::test::sphere_mesh;

TEST_CASE("mesh: box area, normals, volume, bounds are exact", "[geometry][mesh]") {
  const TriangleMesh box = box_mesh(Vec3(-0.1f, 0.0f, 0.0f), Vec3(0.2f, 0.1f, 0.05f));
  const double sx = 0.3, sy = 0.1, sz = 0.05;
  CHECK(surface_area(box) == Approx(2 * (sx * sy + sy * sz + sx * sz)).epsilon(1e-6));
  CHECK(signed_volume(box) == Approx(sx * sy * sz).epsilon(1e-6));
  CHECK(is_closed(box));

  const Eigen::VectorXd areas = face_areas(box);
  REQUIRE(areas.size() == 12);
  double sum = 0.0;
  for (Eigen::Index f = 0; f < areas.size(); ++f) sum += areas[f];
  CHECK(sum == Approx(surface_area(box)));

  // Every normal is a unit axis vector pointing away from the centre.
  const Cloud normals = face_normals(box);
  const Vec3 centre(0.05f, 0.05f, 0.025f);
  for (Eigen::Index f = 0; f < box.num_faces(); ++f) {
    CHECK(normals.col(f).norm() == Approx(1.0f));
    CHECK(normals.col(f).cwiseAbs().maxCoeff() == Approx(1.0f));
    CHECK(normals.col(f).dot(box.vertices.col(box.faces(0, f)) - centre) > 0.0f);
  }

  const Eigen::AlignedBox3f b = bounds(box);
  CHECK(b.min().isApprox(Vec3(-0.1f, 0.0f, 0.0f)));
  CHECK(b.max().isApprox(Vec3(0.2f, 0.1f, 0.05f)));
}

TEST_CASE("mesh: sphere area and volume approach the analytic values", "[geometry][mesh]") {
  const TriangleMesh s = sphere_mesh(Vec3(0.3f, -0.2f, 0.1f), 0.05f, 64, 128);
  CHECK(is_closed(s));
  CHECK(surface_area(s) == Approx(4 * M_PI * 0.05 * 0.05).epsilon(2e-3));
  CHECK(signed_volume(s) == Approx(4.0 / 3.0 * M_PI * 0.05 * 0.05 * 0.05).epsilon(3e-3));
}

TEST_CASE("mesh: degenerate faces have zero area and zero normal", "[geometry][mesh]") {
  TriangleMesh m;
  m.vertices.resize(3, 3);
  m.vertices << 0, 1, 2, 0, 0, 0, 0, 0, 0;  // collinear
  m.faces.resize(3, 1);
  m.faces << 0, 1, 2;
  CHECK(face_areas(m)[0] == 0.0);
  CHECK(face_normals(m).col(0).isZero());
  CHECK_FALSE(is_closed(m));
}

TEST_CASE("mesh: merged concatenates and offsets indices", "[geometry][mesh]") {
  const TriangleMesh a = box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  const TriangleMesh b = box_mesh(Vec3(2, 0, 0), Vec3(3, 2, 1));
  const TriangleMesh m = merged(a, b);
  CHECK(m.num_vertices() == 16);
  CHECK(m.num_faces() == 24);
  CHECK(is_closed(m));
  CHECK(surface_area(m) == Approx(surface_area(a) + surface_area(b)));
  CHECK(signed_volume(m) == Approx(1.0 + 2.0));
  CHECK(bounds(m).max().isApprox(Vec3(3, 2, 1)));
  CHECK(merged(std::vector<TriangleMesh>{TriangleMesh{}, a}).num_faces() == 12);
  CHECK_THROWS_AS(merged(std::vector<TriangleMesh>{}), Error);
}

TEST_CASE("mesh: is_closed detects a missing face and a flipped face", "[geometry][mesh]") {
  TriangleMesh box = box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  TriangleMesh open = box;
  open.faces = box.faces.leftCols(11);
  CHECK_FALSE(is_closed(open));
  TriangleMesh flipped = box;
  std::swap(flipped.faces(1, 0), flipped.faces(2, 0));
  CHECK_FALSE(is_closed(flipped));
}

TEST_CASE("mesh: scaled and transformed", "[geometry][mesh]") {
  const TriangleMesh box = box_mesh(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const TriangleMesh s = scaled(box, Vec3(0.5f, 2.0f, 3.0f));
  CHECK(signed_volume(s) == Approx(8.0 * 3.0));
  CHECK_THROWS_AS(scaled(box, Vec3(1.0f, -1.0f, 1.0f)), Error);
  const TriangleMesh t = transformed(box, pose_from_xyz_yaw(Vec3(1, 2, 3), 0.7f));
  CHECK(signed_volume(t) == Approx(8.0).epsilon(1e-5));
  CHECK(bounds(t).center().isApprox(Vec3(1, 2, 3), 1e-5f));
}

TEST_CASE("mesh: bad input throws clutterest::Error", "[geometry][mesh]") {
  TriangleMesh empty;
  CHECK_THROWS_AS(surface_area(empty), Error);
  TriangleMesh bad = box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  bad.faces(0, 0) = 8;
  CHECK_THROWS_AS(face_areas(bad), Error);
  bad = box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  bad.vertices(0, 0) = std::nanf("");
  CHECK_THROWS_AS(bounds(bad), Error);
  CHECK_THROWS_AS(bounds(Cloud(3, 0)), Error);
}
