#include "clutterest/nn/implicit_train_kernel.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace clutterest;
using namespace clutterest::nn;

namespace {

ImplicitArchitecture hidden_layers(int k) {
  ImplicitArchitecture a;
  a.widths.assign(static_cast<std::size_t>(k + 2), kernel::kHidden);
  a.widths.front() = 3;
  a.widths.back() = 1;
  return a;
}

// random_implicit_parameters with the scales moved off 1 (so that folding them into W is tested)
// and biases large enough for both signs of every pre-activation.
Vector random_parameters(const ImplicitArchitecture& a, std::uint64_t seed) {
  Vector p = random_implicit_parameters(a, seed, 0.5f);
  Rng rng(seed + 1000);
  for (int l = 0; l < a.layers(); ++l)
    for (int j = 0; j < a.out(l); ++j) p[a.s_offset(l) + j] = static_cast<float>(rng.uniform(0.5, 1.5));
  return p;
}

Matrix random_queries(Eigen::Index n, std::uint64_t seed) {
  Rng rng(seed);
  Matrix X(3, n);
  for (Eigen::Index i = 0; i < X.size(); ++i) X.data()[i] = static_cast<float>(rng.uniform(-0.6, 0.6));
  return X;
}

Eigen::RowVectorXf random_gradient(Eigen::Index n, std::uint64_t seed) {
  Rng rng(seed);
  Eigen::RowVectorXf d(n);
  for (Eigen::Index i = 0; i < n; ++i) d[i] = static_cast<float>(rng.uniform(-1.0, 1.0));
  return d;
}

// max |a - b| <= tol * max |b| over [begin, begin + size), with max |b| > 0.
void check_close(const float* a, const float* b, Eigen::Index size, double tol, const std::string& what) {
  double err = 0.0, mag = 0.0;
  for (Eigen::Index i = 0; i < size; ++i) {
    err = std::max(err, std::abs(static_cast<double>(a[i]) - b[i]));
    mag = std::max(mag, std::abs(static_cast<double>(b[i])));
  }
  INFO(what << ": max error " << err << ", largest magnitude " << mag);
  CHECK(mag > 0.0);
  CHECK(err <= tol * mag);
}

// The kernel against implicit_forward / implicit_backward: logits and every tensor of dparams.
template <class B>
void check_against_reference(int hidden, Eigen::Index n, std::uint64_t seed) {
  INFO("hidden layers " << hidden << ", n = " << n);
  const ImplicitArchitecture a = hidden_layers(hidden);
  const Vector p = random_parameters(a, seed);
  const Matrix X = random_queries(n, seed + 1);
  const Eigen::RowVectorXf dlogit = random_gradient(n, seed + 2);
  ImplicitCache c;
  implicit_forward(a, p.data(), X, c);
  Vector ref = Vector::Zero(p.size());
  implicit_backward(a, p.data(), c, dlogit, ref.data(), nullptr);

  const kernel::PackedImplicit k(a, p.data());
  kernel::TrainKernelBuffers w;
  // Buffers that held a larger pass first: nothing of it may leak into this one.
  const Matrix big = random_queries(n + 97, seed + 3);
  std::vector<float> scratch(static_cast<std::size_t>(n + 97));
  kernel::train_forward<B>(k, big.data(), n + 97, w, scratch.data());
  std::vector<float> logits(static_cast<std::size_t>(n));
  kernel::train_forward<B>(k, X.data(), n, w, logits.data());
  check_close(logits.data(), c.logit.data(), n, 1e-4, "logits");
  Vector dp = Vector::Zero(p.size());
  kernel::train_backward<B>(k, p.data(), dlogit.data(), n, w, dp.data());
  for (int l = 0; l < a.layers(); ++l) {
    const std::string layer = "layer " + std::to_string(l);
    check_close(dp.data() + a.w_offset(l), ref.data() + a.w_offset(l), a.s_offset(l) - a.w_offset(l), 1e-4,
                layer + " W");
    check_close(dp.data() + a.s_offset(l), ref.data() + a.s_offset(l), a.out(l), 1e-4, layer + " s");
    check_close(dp.data() + a.b_offset(l), ref.data() + a.b_offset(l), a.out(l), 1e-4, layer + " b");
  }
}

template <class B>
void check_backend() {
  for (const Eigen::Index n : {Eigen::Index{1}, Eigen::Index{47}, Eigen::Index{48}, Eigen::Index{1537}})
    check_against_reference<B>(3, n, 10 + static_cast<std::uint64_t>(n));
  check_against_reference<B>(1, 100, 21);
  check_against_reference<B>(2, 257, 22);
}

}  // namespace

TEST_CASE("the training kernel matches the Eigen reference (TrainBest backend)", "[nn][kernel]") {
  check_backend<kernel::TrainBest>();
}

TEST_CASE("the training kernel matches the Eigen reference (Portable backend)", "[nn][kernel]") {
  check_backend<kernel::Portable>();
}

#if defined(__AVX2__) && defined(__FMA__)
TEST_CASE("the training kernel matches the Eigen reference (Avx2Pair backend)", "[nn][kernel]") {
  check_backend<kernel::Avx2Pair>();
}
#endif

TEST_CASE("train_backward accumulates into dparams", "[nn][kernel]") {
  const ImplicitArchitecture a;
  const Vector p = random_parameters(a, 31);
  const Eigen::Index n = 200;
  const Matrix X = random_queries(n, 32);
  const Eigen::RowVectorXf dlogit = random_gradient(n, 33);
  const kernel::PackedImplicit k(a, p.data());
  kernel::TrainKernelBuffers w;
  std::vector<float> logits(static_cast<std::size_t>(n));
  kernel::train_forward<kernel::TrainBest>(k, X.data(), n, w, logits.data());
  Vector once = Vector::Zero(p.size());
  kernel::train_backward<kernel::TrainBest>(k, p.data(), dlogit.data(), n, w, once.data());
  REQUIRE(once.cwiseAbs().maxCoeff() > 0.0f);
  // The backward pass overwrote the activations with deltas: a new forward pass, the same sum.
  Vector twice = Vector::Zero(p.size());
  for (int r = 0; r < 2; ++r) {
    kernel::train_forward<kernel::TrainBest>(k, X.data(), n, w, logits.data());
    kernel::train_backward<kernel::TrainBest>(k, p.data(), dlogit.data(), n, w, twice.data());
  }
  CHECK(twice == Vector(2.0f * once));  // g + g is exactly 2 g (also as fma(s, G, g))
  // On top of what dparams held (to rounding: dW += s G may be one fused multiply-add).
  Vector base = Vector::LinSpaced(p.size(), -1.0f, 1.0f), acc = base;
  kernel::train_forward<kernel::TrainBest>(k, X.data(), n, w, logits.data());
  kernel::train_backward<kernel::TrainBest>(k, p.data(), dlogit.data(), n, w, acc.data());
  const Vector expected = base + once;
  CHECK((acc - expected).cwiseAbs().maxCoeff() <= 1e-6f * expected.cwiseAbs().maxCoeff());
  CHECK((acc - base).cwiseAbs().maxCoeff() >= 0.5f * once.cwiseAbs().maxCoeff());
}

TEST_CASE("repack gives the packed weights of a fresh PackedImplicit, in place", "[nn][kernel]") {
  const ImplicitArchitecture a;
  const Vector p1 = random_parameters(a, 41), p2 = random_parameters(a, 42);
  kernel::PackedImplicit k(a, p1.data());
  const float* storage = k.w_mid.data();
  kernel::repack(k, a, p2.data());
  const kernel::PackedImplicit fresh(a, p2.data());
  CHECK(k.w_mid.data() == storage);  // no reallocation
  CHECK(k.hidden == fresh.hidden);
  CHECK(k.slope == fresh.slope);
  CHECK(k.w_first == fresh.w_first);
  CHECK(k.b_first == fresh.b_first);
  CHECK(k.wt_first == fresh.wt_first);
  CHECK(k.w_mid == fresh.w_mid);
  CHECK(k.b_mid == fresh.b_mid);
  CHECK(k.wt_mid == fresh.wt_mid);
  CHECK(k.w_last == fresh.w_last);
  CHECK(k.b_last == fresh.b_last);
  // Into storage of another depth.
  ImplicitArchitecture two = hidden_layers(2);
  two.leaky_slope = 0.1f;
  const Vector p3 = random_parameters(two, 43);
  kernel::repack(k, two, p3.data());
  const kernel::PackedImplicit fresh2(two, p3.data());
  CHECK(k.hidden == 2);
  CHECK(k.slope == 0.1f);
  CHECK(k.w_mid == fresh2.w_mid);
  CHECK(k.wt_mid == fresh2.wt_mid);
  CHECK(k.b_mid == fresh2.b_mid);
  CHECK(k.w_last == fresh2.w_last);
  CHECK(k.b_last == fresh2.b_last);
}

TEST_CASE("the training kernel allocates nothing once its buffers are sized", "[nn][kernel]") {
  const ImplicitArchitecture a;
  const Vector p = random_parameters(a, 51);
  const Matrix X = random_queries(300, 52);
  const Eigen::RowVectorXf dlogit = random_gradient(300, 53);
  const kernel::PackedImplicit k(a, p.data());
  kernel::TrainKernelBuffers w;
  std::vector<float> logits(300);
  Vector dp = Vector::Zero(p.size());
  kernel::train_forward<kernel::TrainBest>(k, X.data(), 300, w, logits.data());
  kernel::train_backward<kernel::TrainBest>(k, p.data(), dlogit.data(), 300, w, dp.data());
  const float *xs = w.xs.raw.data(), *acts = w.acts.raw.data(), *dz = w.dz.raw.data();
  for (const Eigen::Index n : {Eigen::Index{300}, Eigen::Index{1}, Eigen::Index{299}}) {
    kernel::train_forward<kernel::TrainBest>(k, X.data(), n, w, logits.data());
    kernel::train_backward<kernel::TrainBest>(k, p.data(), dlogit.data(), n, w, dp.data());
  }
  CHECK(w.xs.raw.data() == xs);
  CHECK(w.acts.raw.data() == acts);
  CHECK(w.dz.raw.data() == dz);
}

TEST_CASE("the training kernel rejects bad input", "[nn][kernel]") {
  using Catch::Matchers::Contains;
  ImplicitArchitecture narrow;
  narrow.widths = {3, 8, 8, 1};
  const Vector pn = random_implicit_parameters(narrow, 61);
  CHECK_THROWS_AS(kernel::PackedImplicit(narrow, pn.data()), Error);
  const ImplicitArchitecture a;
  const Vector p = random_parameters(a, 62);
  kernel::PackedImplicit k(a, p.data());
  CHECK_THROWS_WITH(kernel::repack(k, narrow, pn.data()), Contains("unsupported architecture"));
  CHECK_THROWS_WITH(kernel::repack(k, a, nullptr), Contains("no parameters"));
  CHECK(k.w_mid.size() == 2u * 32u * 32u);  // a failed repack leaves the packed network usable

  const Matrix X = random_queries(10, 63);
  const Eigen::RowVectorXf dlogit = random_gradient(10, 64);
  kernel::TrainKernelBuffers w;
  std::vector<float> logits(10);
  Vector dp = Vector::Zero(p.size());
  using B = kernel::TrainBest;
  CHECK_THROWS_WITH(kernel::train_backward<B>(k, p.data(), dlogit.data(), 10, w, dp.data()),
                    Contains("no forward pass"));
  CHECK_THROWS_WITH(kernel::train_forward<B>(k, X.data(), 0, w, logits.data()), Contains("no queries"));
  CHECK_THROWS_AS(kernel::train_forward<B>(k, X.data(), -3, w, logits.data()), Error);
  CHECK_THROWS_AS(kernel::train_forward<B>(k, nullptr, 10, w, logits.data()), Error);
  CHECK_THROWS_AS(kernel::train_forward<B>(k, X.data(), 10, w, nullptr), Error);
  kernel::train_forward<B>(k, X.data(), 10, w, logits.data());
  CHECK_THROWS_WITH(kernel::train_backward<B>(k, p.data(), dlogit.data(), 9, w, dp.data()),
                    Contains("9 logit gradients for a forward pass over 10 queries"));
  CHECK_THROWS_AS(kernel::train_backward<B>(k, nullptr, dlogit.data(), 10, w, dp.data()), Error);
  CHECK_THROWS_AS(kernel::train_backward<B>(k, p.data(), nullptr, 10, w, dp.data()), Error);
  CHECK_THROWS_AS(kernel::train_backward<B>(k, p.data(), dlogit.data(), 10, w, nullptr), Error);
  Vector used = Vector::Zero(p.size());
  kernel::train_backward<B>(k, p.data(), dlogit.data(), 10, w, used.data());
  CHECK_THROWS_WITH(kernel::train_backward<B>(k, p.data(), dlogit.data(), 10, w, used.data()),
                    Contains("consumed the activations"));
  kernel::train_forward<B>(k, X.data(), 10, w, logits.data());
  const ImplicitArchitecture two = hidden_layers(2);
  const Vector p2 = random_parameters(two, 65);
  const kernel::PackedImplicit k2(two, p2.data());
  CHECK_THROWS_WITH(kernel::train_backward<B>(k2, p2.data(), dlogit.data(), 10, w, dp.data()),
                    Contains("not the one of the forward pass"));
  CHECK(dp == Vector::Zero(p.size()));  // nothing was written by the rejected calls
  // A packed network whose storage does not match its depth.
  kernel::PackedImplicit broken = k;
  broken.w_mid.resize(5);
  CHECK_THROWS_WITH(kernel::train_forward<B>(broken, X.data(), 10, w, logits.data()),
                    Contains("not a 3 -> 32 x k -> 1"));
}
