#include "clutterest/estimate/passthrough.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace clutterest;

static_assert(ScaleEstimatorLike<PassthroughScale>);
static_assert(ShapeEstimatorLike<PassthroughShape>);

TEST_CASE("passthrough estimators: partial cloud plus mirrored points", "[explorer]") {
  Cloud partial(3, 2);
  partial.col(0) = Vec3(0.1f, 0.0f, 0.05f);
  partial.col(1) = Vec3(0.3f, 0.2f, 0.04f);
  const ObjectFrame f = object_frame(partial);  // centroid (0.2, 0.1, 0.045)
  const ScaleEstimate sc = PassthroughScale{}.estimate(partial, f, 1);
  CHECK(sc.factors == Vec3::Ones());
  CHECK(sc.uncertainty == Approx(0.3f));
  const ShapeEstimate s = PassthroughShape{}.estimate(partial, f, sc, 1);
  REQUIRE(s.points.cols() == 4);
  CHECK(s.points.leftCols(2) == partial);
  CHECK(s.points.col(2).isApprox(Vec3(0.3f, 0.2f, 0.05f)));
  CHECK(s.points.col(3).isApprox(Vec3(0.1f, 0.0f, 0.04f)));
  CHECK(s.uncertainty[0] == Approx(0.1f));
  CHECK(s.uncertainty[3] == Approx(0.6f));
  PassthroughShape plain;
  plain.settings.mirror = false;
  CHECK(plain.estimate(partial, f, sc, 1).points.cols() == 2);
  CHECK_THROWS_AS(PassthroughShape{}.estimate(Cloud(3, 0), f, sc, 1), Error);
  PassthroughShape bad;
  bad.settings.mirrored_uncertainty = 1.5f;
  CHECK_THROWS_WITH(bad.estimate(partial, f, sc, 1), Catch::Contains("uncertainties must be in [0, 1]"));
  bad.settings.mirrored_uncertainty = 0.6f;
  bad.settings.observed_uncertainty = std::nanf("");
  CHECK_THROWS_WITH(bad.estimate(partial, f, sc, 1), Catch::Contains("uncertainties must be in [0, 1]"));
}
