#include "clutterest/uncertainty/fusion.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace clutterest;

namespace {
ShapeEstimate four_points() {
  ShapeEstimate s;
  s.points.resize(3, 4);
  s.points.col(0) = Vec3(1.0f, 0.0f, 0.3f);
  s.points.col(1) = Vec3(-1.0f, 0.0f, 0.0f);
  s.points.col(2) = Vec3(0.0f, 0.5f, 0.1f);
  s.points.col(3) = Vec3(0.0f, -0.5f, 0.2f);
  s.uncertainty.resize(4);
  s.uncertainty << 0.1f, 0.2f, 0.3f, 0.4f;
  return s;
}
ScaleEstimate scale_u(float u) {
  ScaleEstimate s;
  s.uncertainty = u;
  return s;
}
}  // namespace

static_assert(UncertaintyFusion<RadialExpFusion>);
static_assert(UncertaintyFusion<LinearFusion>);
static_assert(UncertaintyFusion<MaxFusion>);
static_assert(UncertaintyFusion<EitherFusion>);

TEST_CASE("Eq. (7) matches hand-computed values", "[fusion]") {
  // Centre (0, 0) in x-y, r = 1; d = 1, 1, 0.5, 0.5; U_scale = 0.5, lambda = 0.8.
  const RadialGeometry g = radial_geometry(four_points().points);
  CHECK(g.centre.norm() < 1e-6f);
  CHECK(g.radius == Approx(1.0f));
  const Scalars u = RadialExpFusion{}.fuse(four_points(), scale_u(0.5f));
  REQUIRE(u.size() == 4);
  const double e = std::exp(-0.5);
  CHECK(u[0] == Approx(0.8 * 0.1 + 0.2 * 0.5 * 1.0));
  CHECK(u[1] == Approx(0.8 * 0.2 + 0.2 * 0.5 * 1.0));
  CHECK(u[2] == Approx(0.8 * 0.3 + 0.2 * 0.5 * e));
  CHECK(u[3] == Approx(0.8 * 0.4 + 0.2 * 0.5 * e));
  CHECK(u[2] == Approx(0.3006531).epsilon(1e-5));

  RadialExpFusion f;
  f.settings.lambda = 1.0f;  // shape only
  const Scalars s = f.fuse(four_points(), scale_u(0.9f));
  CHECK(s[3] == Approx(0.4f));
  f.settings.lambda = 0.0f;  // scale only: exp(-(r - d) / r)
  const Scalars c = f.fuse(four_points(), scale_u(1.0f));
  CHECK(c[0] == Approx(1.0f));
  CHECK(c[2] == Approx(e));
}

TEST_CASE("Eq. (7)'s presets: another lambda - by name through a fusion choice", "[fusion]") {
  const double e = std::exp(-0.5);
  for (const auto& [flag, lambda] : {std::pair{"radial-exp-0.6", 0.6}, {"radial-exp-0.4", 0.4}}) {
    INFO(flag);
    const FusionChoice<RadialExpFusion, LinearFusion> f(flag);
    const Scalars u = f.fuse(four_points(), scale_u(0.5f));
    CHECK(u[0] == Approx(lambda * 0.1 + (1.0 - lambda) * 0.5 * 1.0));
    CHECK(u[3] == Approx(lambda * 0.4 + (1.0 - lambda) * 0.5 * e));
  }
  // The plain name is the paper's lambda.
  const Scalars p = FusionChoice<RadialExpFusion, LinearFusion>("radial-exp").fuse(four_points(), scale_u(0.5f));
  CHECK(p[0] == Approx(0.8 * 0.1 + 0.2 * 0.5));
}

TEST_CASE("linear and max fusion", "[fusion]") {
  const Scalars l = LinearFusion{}.fuse(four_points(), scale_u(0.5f));
  CHECK(l[0] == Approx(0.18f));
  CHECK(l[3] == Approx(0.42f));
  const Scalars m = MaxFusion{}.fuse(four_points(), scale_u(0.25f));
  CHECK(m[0] == Approx(0.25f));
  CHECK(m[2] == Approx(0.3f));
  CHECK(m[3] == Approx(0.4f));
}

TEST_CASE("either fusion: a point is right only when its shape and its scale are", "[fusion]") {
  // 1 - (1 - U_shape)(1 - U_scale), by hand for U_scale = 0.25 and 0.
  const Scalars e = EitherFusion{}.fuse(four_points(), scale_u(0.25f));
  REQUIRE(e.size() == 4);
  CHECK(e[0] == Approx(1.0 - 0.9 * 0.75));
  CHECK(e[1] == Approx(0.4));
  CHECK(e[2] == Approx(1.0 - 0.7 * 0.75));
  CHECK(e[3] == Approx(0.55));
  const Scalars shape_only = EitherFusion{}.fuse(four_points(), scale_u(0.0f));
  for (Eigen::Index i = 0; i < 4; ++i) CHECK(shape_only[i] == Approx(four_points().uncertainty[i]));
  CHECK((EitherFusion{}.fuse(four_points(), scale_u(1.0f)).array() == 1.0f).all());
  // Never below either input, and symmetric in the two: swapping a point's U_shape with U_scale
  // gives the same value.
  for (const float us : {0.0f, 0.1f, 0.5f, 0.9f}) {
    const Scalars f = EitherFusion{}.fuse(four_points(), scale_u(us));
    for (Eigen::Index i = 0; i < 4; ++i) {
      const float ush = four_points().uncertainty[i];
      CHECK(f[i] >= std::max(ush, us) - 1e-6f);
      ShapeEstimate swapped = four_points();
      swapped.uncertainty.setConstant(us);
      CHECK(EitherFusion{}.fuse(swapped, scale_u(ush))[i] == Approx(f[i]));
    }
  }
  ShapeEstimate bad = four_points();
  bad.uncertainty[2] = std::nanf("");
  CHECK_THROWS_WITH(EitherFusion{}.fuse(bad, scale_u(0.5f)), Catch::Contains("EitherFusion"));
}

TEST_CASE("fusion output stays in [0, 1], a single point is its own rim", "[fusion]") {
  ShapeEstimate s;
  s.points = Cloud::Zero(3, 1);
  s.uncertainty = Scalars::Constant(1, 1.0f);
  CHECK(RadialExpFusion{}.fuse(s, scale_u(1.0f))[0] == Approx(1.0f));
  s.uncertainty[0] = 0.0f;
  CHECK(RadialExpFusion{}.fuse(s, scale_u(0.5f))[0] == Approx(0.1f));
  ShapeEstimate empty;
  CHECK(RadialExpFusion{}.fuse(empty, scale_u(0.5f)).size() == 0);
}

TEST_CASE("fusion rejects bad input", "[fusion]") {
  ShapeEstimate s = four_points();
  s.uncertainty.resize(3);
  CHECK_THROWS_AS(RadialExpFusion{}.fuse(s, scale_u(0.5f)), Error);
  s = four_points();
  s.points(0, 0) = std::nanf("");
  CHECK_THROWS_AS(LinearFusion{}.fuse(s, scale_u(0.5f)), Error);
  RadialExpFusion f;
  f.settings.lambda = 1.5f;
  CHECK_THROWS_WITH(f.fuse(four_points(), scale_u(0.5f)), Catch::Contains("lambda"));
}
