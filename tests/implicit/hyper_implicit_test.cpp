#include "clutterest/implicit/hyper_implicit.hpp"

#include <catch2/catch.hpp>

#include "../nn/gradcheck.hpp"

using namespace clutterest;

static_assert(ImplicitFunction<HyperImplicit>);
static_assert(ImplicitSource<HyperSource>);
static_assert(ImplicitSource<FixedSource<HyperImplicit>>);

TEST_CASE("HyperImplicit gradient matches finite differences", "[implicit][gradient]") {
  nn::ImplicitArchitecture a;
  const HyperImplicit f(a, nn::random_implicit_parameters(a, 21, 0.2f));
  Cloud p = gradcheck::random_matrix(3, 40, 22, 0.3);
  Scalars g;
  Cloud dg;
  f.gradient(p, g, dg);
  const Eigen::VectorXf R = gradcheck::random_matrix(40, 1, 23);
  const Cloud weighted = dg * R.asDiagonal();
  auto loss = [&] {
    Scalars gg;
    f.evaluate(p, gg);
    return gradcheck::dot(R, gg);
  };
  CHECK(gradcheck::relative_error(loss, p.data(), weighted.data(), p.size(), 1e-3f) < 2e-2);
}

TEST_CASE("HyperImplicit fast path equals the Eigen reference", "[implicit]") {
  for (const std::vector<int>& widths :
       {std::vector<int>{3, 32, 32, 32, 1}, std::vector<int>{3, 32, 1}, std::vector<int>{3, 16, 8, 1}}) {
    nn::ImplicitArchitecture a;
    a.widths = widths;
    const HyperImplicit f(a, nn::random_implicit_parameters(a, 31, 0.2f));
    for (Eigen::Index n : {1, 47, 48, 49, 200}) {
      const Cloud p = gradcheck::random_matrix(3, n, 32 + n, 0.3);
      Scalars g, gr;
      Cloud dg, dgr;
      f.gradient(p, g, dg);
      f.gradient_reference(p, gr, dgr);
      CHECK((g - gr).cwiseAbs().maxCoeff() < 1e-5f);
      CHECK((dg - dgr).cwiseAbs().maxCoeff() < 1e-4f * std::max(1.0f, dgr.cwiseAbs().maxCoeff()));
      Scalars ge;
      f.evaluate(p, ge);
      CHECK((ge - gr).cwiseAbs().maxCoeff() < 1e-5f);
    }
  }
}

TEST_CASE("HyperImplicit validates its parameters", "[implicit]") {
  nn::ImplicitArchitecture a;
  CHECK_THROWS_AS(HyperImplicit(a, nn::Vector::Zero(10)), Error);
  nn::Vector p = nn::random_implicit_parameters(a, 1);
  p[5] = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(HyperImplicit(a, p), Error);
  Scalars g;
  CHECK_THROWS_AS(HyperImplicit().evaluate(Cloud::Zero(3, 2), g), Error);
}

TEST_CASE("HyperSource runs the hyper-network for one object", "[implicit]") {
  nn::HyperNetworkArchitecture a;
  a.encoder.widths = {16, 32};
  a.trunk = {32};
  HyperSource s{nn::HyperNetwork(a, 3)};
  CHECK(s.input_channels() == 3);
  const HyperImplicit f = s.implicit_for(gradcheck::random_matrix(3, 50, 4, 0.3));
  CHECK(f.parameters().size() == 2370);
  CHECK_THROWS_AS(HyperSource().implicit_for(nn::Matrix::Zero(3, 4)), Error);
}

TEST_CASE("both kernel backends equal the Eigen reference", "[implicit]") {
  nn::ImplicitArchitecture a;
  const nn::Vector params = nn::random_implicit_parameters(a, 41, 0.3f);
  const HyperImplicit f(a, params);
  CHECK(f.fast());
  nn::ImplicitArchitecture other;
  other.widths = {3, 16, 1};
  CHECK_FALSE(HyperImplicit(other, nn::random_implicit_parameters(other, 1)).fast());
  const nn::kernel::PackedImplicit packed(a, params.data());
  const Cloud p = gradcheck::random_matrix(3, 100, 42, 0.4);
  Scalars gr;
  Cloud dgr;
  f.gradient_reference(p, gr, dgr);
  Scalars g(100);
  Cloud dg(3, 100);
  nn::kernel::run<nn::kernel::Portable>(packed, p.data(), 100, g.data(), dg.data());
  CHECK((g - gr).cwiseAbs().maxCoeff() < 1e-5f);
  CHECK((dg - dgr).cwiseAbs().maxCoeff() < 1e-4f);
  nn::kernel::run<nn::kernel::Best>(packed, p.data(), 100, g.data(), dg.data());
  CHECK((g - gr).cwiseAbs().maxCoeff() < 1e-5f);
  CHECK((dg - dgr).cwiseAbs().maxCoeff() < 1e-4f);
}

namespace {
template <class B>
void check_transposes() {
  constexpr int n = B::lanes;
  alignas(64) float xyz[3 * n], back[3 * n];
  alignas(64) float x[n], y[n], z[n];
  for (int i = 0; i < 3 * n; ++i) xyz[i] = static_cast<float>(i) + 0.25f;
  B::deinterleave3(xyz, x, y, z);
  for (int k = 0; k < n; ++k) {
    CHECK(x[k] == xyz[3 * k]);
    CHECK(y[k] == xyz[3 * k + 1]);
    CHECK(z[k] == xyz[3 * k + 2]);
  }
  B::interleave3(x, y, z, back);
  for (int i = 0; i < 3 * n; ++i) CHECK(back[i] == xyz[i]);
}
}  // namespace

TEST_CASE("kernel backends move points between xyz order and SoA exactly", "[implicit]") {
  check_transposes<nn::kernel::Portable>();
  check_transposes<nn::kernel::Best>();
#if defined(__AVX2__) && defined(__FMA__)
  check_transposes<nn::kernel::Avx2>();
#endif
}

#if defined(__AVX2__) && defined(__FMA__)
TEST_CASE("the AVX2 kernel equals the Eigen reference", "[implicit]") {
  // Best is AVX-512 where the compiler targets it; AVX2 is checked on its own as well.
  nn::ImplicitArchitecture a;
  const nn::Vector params = nn::random_implicit_parameters(a, 43, 0.3f);
  const HyperImplicit f(a, params);
  const nn::kernel::PackedImplicit packed(a, params.data());
  for (Eigen::Index n : {1, 15, 16, 17, 23, 24, 25, 100}) {
    const Cloud p = gradcheck::random_matrix(3, n, 44 + n, 0.4);
    Scalars gr, g(n);
    Cloud dgr, dg(3, n);
    f.gradient_reference(p, gr, dgr);
    nn::kernel::run<nn::kernel::Avx2>(packed, p.data(), n, g.data(), dg.data());
    CHECK((g - gr).cwiseAbs().maxCoeff() < 1e-5f);
    CHECK((dg - dgr).cwiseAbs().maxCoeff() < 1e-4f);
    nn::kernel::run<nn::kernel::Avx2>(packed, p.data(), n, g.data(), nullptr);
    CHECK((g - gr).cwiseAbs().maxCoeff() < 1e-5f);
  }
  // The sigmoid saturates without NaN or a wrong sign far from the surface.
  nn::Vector big = params * 40.0f;
  const nn::kernel::PackedImplicit loud(a, big.data());
  const HyperImplicit fl(a, big);
  const Cloud p = gradcheck::random_matrix(3, 48, 45, 1.0);
  Scalars gl(48), glr;
  Cloud dgl(3, 48), dglr;
  fl.gradient_reference(p, glr, dglr);
  nn::kernel::run<nn::kernel::Avx2>(loud, p.data(), 48, gl.data(), dgl.data());
  CHECK(gl.allFinite());
  CHECK((gl - glr).cwiseAbs().maxCoeff() < 1e-5f);
}
#endif
