// The UncertaintyFusion contract, for every fusion: one value per point in [0, 1]; monotone in
// U_shape and in U_scale; 0 when nothing is uncertain; unchanged by moving the object on the
// table; and each policy's formula at the centre (d = 0), half way and on the rim (d = r).

#include <catch2/catch.hpp>

#include <cmath>

#include "clutterest/core/random.hpp"
#include "clutterest/uncertainty/fusion.hpp"

using namespace clutterest;

namespace fusion_conformance {
// The formula of each policy for U_shape a, U_scale b and t = d / r (defaults: lambda 0.8).
double expected(const RadialExpFusion&, double a, double b, double t) { return 0.8 * a + 0.2 * b * std::exp(t - 1.0); }
double expected(const LinearFusion&, double a, double b, double) { return 0.8 * a + 0.2 * b; }
double expected(const MaxFusion&, double a, double b, double) { return std::max(a, b); }

// A random object: n points in a 10 cm disc about (x, y), U_shape uniform in [0, 1].
ShapeEstimate random_shape(Eigen::Index n, std::uint64_t seed, float x = 0.1f, float y = -0.2f) {
  Rng rng(seed);
  ShapeEstimate s;
  s.points.resize(3, n);
  s.uncertainty.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    s.points.col(i) =
        Vec3(x + float(rng.uniform(-0.07, 0.07)), y + float(rng.uniform(-0.07, 0.07)), float(rng.uniform(0.0, 0.1)));
    s.uncertainty[i] = static_cast<float>(rng.uniform());
  }
  return s;
}
ScaleEstimate scale_u(float u) {
  ScaleEstimate s;
  s.uncertainty = u;
  return s;
}
}  // namespace fusion_conformance

#define CLUTTEREST_FUSIONS RadialExpFusion, LinearFusion, MaxFusion

TEMPLATE_TEST_CASE("fusion contract: one value per point, in [0, 1], 0 when all is certain", "[fusion][conformance]",
                   CLUTTEREST_FUSIONS) {
  STATIC_REQUIRE(UncertaintyFusion<TestType>);
  using namespace fusion_conformance;
  const TestType f;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const ShapeEstimate s = random_shape(50, seed);
    for (float b : {0.0f, 0.3f, 1.0f}) {
      const Scalars u = f.fuse(s, scale_u(b));
      REQUIRE(u.size() == s.points.cols());
      CHECK(u.minCoeff() >= 0.0f);
      CHECK(u.maxCoeff() <= 1.0f);
    }
  }
  ShapeEstimate certain = random_shape(30, 3);
  certain.uncertainty.setZero();
  CHECK(f.fuse(certain, scale_u(0.0f)).cwiseAbs().maxCoeff() == 0.0f);
}

TEMPLATE_TEST_CASE("fusion contract: monotone in U_shape and U_scale", "[fusion][conformance]", CLUTTEREST_FUSIONS) {
  using namespace fusion_conformance;
  const TestType f;
  const ShapeEstimate s = random_shape(200, 7);
  const Scalars base = f.fuse(s, scale_u(0.4f));
  // More scale uncertainty: no point becomes more certain.
  CHECK(((f.fuse(s, scale_u(0.6f)) - base).array() >= 0.0f).all());
  // More shape uncertainty on some points: those do not fall, the others do not change (the
  // geometry is the same).
  ShapeEstimate more = s;
  for (Eigen::Index i = 0; i < more.uncertainty.size(); i += 3)
    more.uncertainty[i] = std::min(1.0f, more.uncertainty[i] + 0.2f);
  const Scalars u = f.fuse(more, scale_u(0.4f));
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    if (i % 3 == 0)
      CHECK(u[i] >= base[i]);
    else
      CHECK(u[i] == base[i]);
  }
}

TEMPLATE_TEST_CASE("fusion contract: the formula at the centre, half way and on the rim", "[fusion][conformance]",
                   CLUTTEREST_FUSIONS) {
  using namespace fusion_conformance;
  const TestType f;
  // Centre (0.2, 0.1) in x-y: a point there, two at d = 0.5 r, two on the rim (r = 0.04).
  ShapeEstimate s;
  s.points.resize(3, 5);
  s.points << 0.2f, 0.22f, 0.18f, 0.24f, 0.16f,  //
      0.1f, 0.1f, 0.1f, 0.1f, 0.1f,              //
      0.05f, 0.0f, 0.1f, 0.02f, 0.03f;
  const double t[5] = {0.0, 0.5, 0.5, 1.0, 1.0};
  for (float a : {0.0f, 0.25f, 0.9f}) {
    for (float b : {0.0f, 0.5f, 1.0f}) {
      s.uncertainty = Scalars::Constant(5, a);
      const Scalars u = f.fuse(s, scale_u(b));
      for (int i = 0; i < 5; ++i) {
        INFO("U_shape " << a << ", U_scale " << b << ", d / r " << t[i]);
        CHECK(u[i] == Approx(expected(f, a, b, t[i])).margin(1e-6));
      }
    }
  }
}

TEMPLATE_TEST_CASE("fusion contract: moving the object on the table changes nothing", "[fusion][conformance]",
                   CLUTTEREST_FUSIONS) {
  using namespace fusion_conformance;
  const TestType f;
  const Scalars here = f.fuse(random_shape(100, 11, 0.1f, -0.2f), scale_u(0.7f));
  const Scalars there = f.fuse(random_shape(100, 11, -0.3f, 0.25f), scale_u(0.7f));
  CHECK((here - there).cwiseAbs().maxCoeff() <= 1e-5f);
}
