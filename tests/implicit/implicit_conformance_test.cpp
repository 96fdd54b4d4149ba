// The ImplicitFunction contract, for every implicit of the library: confidence in [0, 1];
// gradient() returns the same g as evaluate() and, where the field is differentiable, dg equal to
// central finite differences; a batch gives what its points give one by one; an empty batch gives
// empty outputs. (Per-type values and the randomised gradient checks live in the other files.)

#include <catch2/catch.hpp>

#include "clutterest/core/random.hpp"
#include "clutterest/geometry/prism.hpp"
#include "clutterest/implicit/analytic.hpp"
#include "clutterest/implicit/hyper_implicit.hpp"
#include "clutterest/implicit/prism_implicit.hpp"

using namespace clutterest;

namespace implicit_conformance {
// An implicit with the box its queries are drawn from, the finite-difference step and the
// tolerance on dg (1 / units of the field) that suit its length scale, and `kink`: a forward and
// a backward difference further apart than this mark a point where g is not differentiable
// (smooth, they differ by h g'' only: 0.2 at most for the analytic ones, sigma 0.1).
template <class F>
struct Fixture {
  F f;
  Vec3 lo, hi;
  float h = 1e-3f;
  float tol = 2e-2f;
  float kink = 0.5f;
};

template <class F>
Fixture<F> fixture();
template <>
Fixture<SphereImplicit> fixture() {
  return {{{Vec3(0.05f, 0, 0), 0.25f}, 0.1f}, Vec3::Constant(-0.5f), Vec3::Constant(0.5f)};
}
template <>
Fixture<BoxImplicit> fixture() {
  return {{{Vec3::Zero(), Vec3(0.3f, 0.2f, 0.25f)}, 0.1f}, Vec3::Constant(-0.5f), Vec3::Constant(0.5f)};
}
template <>
Fixture<CylinderImplicit> fixture() {
  return {{{Vec3::Zero(), 0.2f, 0.15f}, 0.1f}, Vec3::Constant(-0.5f), Vec3::Constant(0.5f)};
}
template <>
Fixture<HyperImplicit> fixture() {
  const nn::ImplicitArchitecture a;
  return {HyperImplicit(a, nn::random_implicit_parameters(a, 21, 0.2f)),
          Vec3::Constant(-0.6f),
          Vec3::Constant(0.6f),
          1e-3f,
          2e-2f,
          2e-2f};
}
template <>
Fixture<PrismImplicit> fixture() {
  std::vector<Vec3> top;  // the top of a 10 cm box seen from above
  for (float x = -0.049f; x < 0.05f; x += 0.004f)
    for (float y = -0.049f; y < 0.05f; y += 0.004f) top.emplace_back(x, y, 0.1f);
  Cloud c(3, static_cast<Eigen::Index>(top.size()));
  for (std::size_t i = 0; i < top.size(); ++i) c.col(static_cast<Eigen::Index>(i)) = top[i];
  // sigma 2 cm: |dg| up to 1 / (sigma sqrt(e)) = 30 per metre, h g'' up to 0.05.
  return {
      PrismImplicit(extruded_prism(c)), Vec3(-0.08f, -0.08f, -0.02f), Vec3(0.08f, 0.08f, 0.14f), 2e-5f, 0.05f, 0.5f};
}

template <class F>
Cloud queries(const Fixture<F>& x, Eigen::Index n, std::uint64_t seed) {
  Rng rng(seed);
  Cloud p(3, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) p(k, i) = static_cast<float>(rng.uniform(x.lo[k], x.hi[k]));
  return p;
}

template <class F>
float g_at(const F& f, const Vec3& p) {
  Scalars g;
  f.evaluate(Cloud(p), g);
  return g[0];
}
}  // namespace implicit_conformance

#define CLUTTEREST_IMPLICITS SphereImplicit, BoxImplicit, CylinderImplicit, HyperImplicit, PrismImplicit

TEMPLATE_TEST_CASE("implicit contract: confidence in [0, 1], the same g from gradient()", "[implicit][conformance]",
                   CLUTTEREST_IMPLICITS) {
  STATIC_REQUIRE(ImplicitFunction<TestType>);
  using namespace implicit_conformance;
  const Fixture<TestType> x = fixture<TestType>();
  Fixture<TestType> wide = x;  // also far outside the object
  wide.lo *= 3.0f, wide.hi *= 3.0f;
  for (const Cloud& p : {queries(x, 500, 1), queries(wide, 500, 2)}) {
    Scalars g, g2;
    Cloud dg;
    x.f.evaluate(p, g);
    x.f.gradient(p, g2, dg);
    REQUIRE(g.size() == p.cols());
    REQUIRE(dg.cols() == p.cols());
    CHECK(g.allFinite());
    CHECK(dg.allFinite());
    CHECK(g.minCoeff() >= 0.0f);
    CHECK(g.maxCoeff() <= 1.0f);
    CHECK((g - g2).cwiseAbs().maxCoeff() <= 1e-6f);
  }
}

TEMPLATE_TEST_CASE("implicit contract: the gradient is the central difference where g is smooth",
                   "[implicit][conformance]", CLUTTEREST_IMPLICITS) {
  using namespace implicit_conformance;
  const Fixture<TestType> x = fixture<TestType>();
  const Cloud p = queries(x, 200, 3);
  Scalars g;
  Cloud dg;
  x.f.gradient(p, g, dg);
  int smooth = 0;
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const Vec3 q = p.col(i);
    const float g0 = g_at(x.f, q);
    Vec3 central, jump;
    for (int k = 0; k < 3; ++k) {
      const Vec3 e = x.h * Vec3::Unit(k);
      const float gp = g_at(x.f, Vec3(q + e)), gm = g_at(x.f, Vec3(q - e));
      central[k] = (gp - gm) / (2.0f * x.h);
      jump[k] = ((gp - g0) - (g0 - gm)) / x.h;  // forward minus backward difference
    }
    if (jump.cwiseAbs().maxCoeff() > x.kink) continue;  // a kink (max of terms, box edges)
    ++smooth;
    INFO("point " << q.transpose() << ": dg " << dg.col(i).transpose() << ", central " << central.transpose());
    CHECK((dg.col(i) - central).cwiseAbs().maxCoeff() <= x.tol);
  }
  CHECK(smooth >= 160);  // most of the box is smooth
}

TEMPLATE_TEST_CASE("implicit contract: a batch gives its points one by one, empty in, empty out",
                   "[implicit][conformance]", CLUTTEREST_IMPLICITS) {
  using namespace implicit_conformance;
  const Fixture<TestType> x = fixture<TestType>();
  const Cloud p = queries(x, 37, 4);  // not a multiple of any SIMD width
  Scalars g;
  Cloud dg;
  x.f.gradient(p, g, dg);
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    Scalars gi;
    Cloud dgi;
    x.f.gradient(p.col(i), gi, dgi);
    REQUIRE(gi.size() == 1);
    CHECK(std::abs(gi[0] - g[i]) <= 1e-6f);
    CHECK((dgi.col(0) - dg.col(i)).cwiseAbs().maxCoeff() <= 1e-5f * std::max(1.0f, dg.col(i).cwiseAbs().maxCoeff()));
  }
  // Outputs of the wrong size are resized; an empty batch empties them.
  Scalars e = Scalars::Ones(5);
  Cloud de = Cloud::Ones(3, 5);
  x.f.evaluate(Cloud(3, 0), e);
  CHECK(e.size() == 0);
  e = Scalars::Ones(5);
  x.f.gradient(Cloud(3, 0), e, de);
  CHECK(e.size() == 0);
  CHECK(de.cols() == 0);
}
