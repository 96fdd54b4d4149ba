#include "clutterest/geometry/sampling.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "test_meshes.hpp"

using namespace clutterest;

namespace {
// Barycentric coordinates of p in triangle (a, b, c) (p assumed in the plane).
Eigen::Vector3d barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Eigen::Vector3d v0 = (b - a).cast<double>(), v1 = (c - a).cast<double>(), v2 = (p - a).cast<double>();
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  return {1.0 - v - w, v, w};
}
}  // namespace

TEST_CASE("sample_surface: face counts follow the face areas (chi-square)", "[geometry][sampling]") {
  const TriangleMesh soup = test::triangle_soup(40, 7);
  const Eigen::Index n = 200000;
  const SurfaceSamples s = sample_surface_with_normals(soup, n, 11);
  const Eigen::VectorXd areas = face_areas(soup);
  const double total = surface_area(soup);
  std::vector<double> counts(40, 0.0);
  for (Eigen::Index f : s.faces) counts[static_cast<std::size_t>(f)] += 1.0;
  double chi2 = 0.0;
  for (int f = 0; f < 40; ++f) {
    const double expected = n * areas[f] / total;
    chi2 += (counts[f] - expected) * (counts[f] - expected) / expected;
  }
  INFO("chi2 = " << chi2);
  // 39 degrees of freedom: mean 39, P(chi2 > 80) ~ 1e-4.
  CHECK(chi2 < 80.0);
  CHECK(chi2 > 10.0);  // far too good a fit would mean the counts are not random
}

TEST_CASE("sample_surface: uniform inside a face (four midpoint sub-triangles)", "[geometry][sampling]") {
  TriangleMesh tri;
  tri.vertices.resize(3, 3);
  tri.vertices << 0.0f, 0.3f, 0.05f,  //
      0.0f, 0.02f, 0.2f,              //
      0.1f, 0.0f, 0.04f;
  tri.faces.resize(3, 1);
  tri.faces << 0, 1, 2;
  const Eigen::Index n = 80000;
  const SurfaceSamples s = sample_surface_with_normals(tri, n, 3);
  const Vec3 normal = face_normals(tri).col(0);
  double counts[4] = {0, 0, 0, 0};
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec3 p = s.points.col(i);
    REQUIRE(std::abs((p - tri.vertices.col(0)).dot(normal)) < 1e-6f);  // in the plane
    const Eigen::Vector3d w = barycentric(p, tri.vertices.col(0), tri.vertices.col(1), tri.vertices.col(2));
    REQUIRE(w.minCoeff() > -1e-5);
    // Sub-triangle: one of the corners (w_k > 1/2) or the middle one.
    int k = 3;
    for (int j = 0; j < 3; ++j) {
      if (w[j] > 0.5) k = j;
    }
    counts[k] += 1.0;
    REQUIRE(s.normals.col(i).isApprox(normal));
    REQUIRE(s.faces[static_cast<std::size_t>(i)] == 0);
  }
  double chi2 = 0.0;
  for (double c : counts) chi2 += (c - n / 4.0) * (c - n / 4.0) / (n / 4.0);
  CHECK(chi2 < 16.3);  // 3 degrees of freedom, P ~ 1e-3
}

TEST_CASE("sample_surface: points lie on a sphere and are seeded", "[geometry][sampling]") {
  const TriangleMesh sphere = test::sphere_mesh(Vec3(0.1f, 0.2f, 0.3f), 0.05f, 32, 64);
  const Cloud a = sample_surface(sphere, 5000, 42);
  const Cloud b = sample_surface(sphere, 5000, 42);
  const Cloud c = sample_surface(sphere, 5000, 43);
  CHECK(a == b);
  CHECK(a != c);
  CHECK(sample_surface_with_normals(sphere, 5000, 42).points == a);
  float rmin = 1e9f, rmax = 0.0f;  // (loops: GCC 12 warns on Eigen's AVX-512 reductions)
  for (Eigen::Index i = 0; i < a.cols(); ++i) {
    const float r = (a.col(i) - Vec3(0.1f, 0.2f, 0.3f)).norm();
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
  }
  CHECK(rmax <= 0.05f + 1e-6f);
  CHECK(rmin > 0.05f * 0.99f);  // the polyhedron's sagitta is < 0.5 %
  // Uniform on the sphere: the mean is the centre, the upper half holds half the points.
  const Vec3 mean = a.rowwise().mean();
  CHECK((mean - Vec3(0.1f, 0.2f, 0.3f)).norm() < 0.002f);
  const double upper = static_cast<double>((a.row(2).array() > 0.3f).count()) / 5000.0;
  CHECK(upper == Approx(0.5).margin(0.03));
}

TEST_CASE("sample_surface: zero-area faces are never chosen", "[geometry][sampling]") {
  TriangleMesh m = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  m.faces.conservativeResize(3, 13);
  m.faces.col(12) << 0, 0, 1;  // degenerate, last
  const SurfaceSamples s = sample_surface_with_normals(m, 20000, 5);
  for (Eigen::Index f : s.faces) REQUIRE(f != 12);
}

TEST_CASE("sample_surface: bad input throws", "[geometry][sampling]") {
  TriangleMesh flat;
  flat.vertices = Cloud::Zero(3, 3);
  flat.faces.resize(3, 1);
  flat.faces << 0, 1, 2;
  CHECK_THROWS_AS(sample_surface(flat, 10, 0), Error);
  CHECK_THROWS_AS(sample_surface(TriangleMesh{}, 10, 0), Error);
  CHECK_THROWS_AS(sample_surface(test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1)), -1, 0), Error);
  CHECK(sample_surface(test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1)), 0, 0).cols() == 0);
}
