#include "clutterest/explore/completion.hpp"

#include <catch2/catch.hpp>

#include "clutterest/core/error.hpp"

using namespace clutterest;

namespace {
// The default top-down camera 1 m above an empty table: every pixel sees depth 1.
Observation empty_table() {
  Observation o;
  o.camera = Camera::top_down();
  o.depth = DepthImage(o.camera.intrinsics.width, o.camera.intrinsics.height, 1.0f);
  return o;
}

ShapeEstimate shape_of(std::initializer_list<Vec3> points) {
  ShapeEstimate s;
  s.points.resize(3, static_cast<Eigen::Index>(points.size()));
  Eigen::Index i = 0;
  for (const Vec3& p : points) s.points.col(i++) = p;
  s.uncertainty = Scalars::LinSpaced(s.points.cols(), 0.1f, 0.9f);
  return s;
}
}  // namespace

TEST_CASE("completion: the free-space rule removes what the camera saw through, with its uncertainties",
          "[completion]") {
  const Observation o = empty_table();
  // Above the table (free), on it (surface), under it (hidden), far outside the image (unknown).
  ShapeEstimate s = shape_of({Vec3(0.1f, 0.0f, 0.2f), Vec3(0.1f, 0.0f, 0.001f), Vec3(0.0f, 0.1f, -0.05f),
                              Vec3(0.0f, 0.05f, 0.3f), Vec3(5.0f, 0.0f, 0.1f)});
  const Scalars u = s.uncertainty;
  CHECK(remove_free_space_points(s, o, {}) == 2);
  REQUIRE(s.points.cols() == 3);
  CHECK(s.points.col(0) == Vec3(0.1f, 0.0f, 0.001f));
  CHECK(s.points.col(1) == Vec3(0.0f, 0.1f, -0.05f));
  CHECK(s.points.col(2) == Vec3(5.0f, 0.0f, 0.1f));
  CHECK(s.uncertainty[0] == u[1]);
  CHECK(s.uncertainty[1] == u[2]);
  CHECK(s.uncertainty[2] == u[4]);
  // A shape entirely in free space is left as it is (never emptied).
  ShapeEstimate air = shape_of({Vec3(0.1f, 0.0f, 0.2f), Vec3(-0.1f, 0.0f, 0.3f)});
  const ShapeEstimate before = air;
  CHECK(remove_free_space_points(air, o, {}) == 0);
  CHECK(air.points == before.points);
  ShapeEstimate bad = shape_of({Vec3(0.1f, 0.0f, 0.2f)});
  bad.uncertainty.resize(2);
  CHECK_THROWS_WITH(remove_free_space_points(bad, o, {}), Catch::Contains("one uncertainty per point"));
}

TEST_CASE("completion: concat_shapes keeps the order, the uncertainties and the counters of both", "[completion]") {
  ShapeEstimate a = shape_of({Vec3(1, 2, 3), Vec3(4, 5, 6)});
  ShapeEstimate b = shape_of({Vec3(7, 8, 9)});
  a.accepted = 5;
  a.proposal_iterations = 100;
  b.accepted = 2;
  b.proposal_iterations = 20;
  b.fallback = true;
  const ShapeEstimate c = concat_shapes(a, b);
  REQUIRE(c.points.cols() == 3);
  CHECK(c.points.leftCols(2) == a.points);
  CHECK(c.points.col(2) == b.points.col(0));
  CHECK(c.uncertainty.head(2) == a.uncertainty);
  CHECK(c.uncertainty[2] == b.uncertainty[0]);
  CHECK(c.accepted == 7);
  CHECK(c.proposal_iterations == 120);
  CHECK(c.fallback);
  CHECK_FALSE(concat_shapes(a, a).fallback);
}
