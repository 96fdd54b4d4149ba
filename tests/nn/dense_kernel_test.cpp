#include "clutterest/nn/dense_kernel.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

#include "clutterest/core/random.hpp"
#include "clutterest/nn/point_encoder.hpp"

using namespace clutterest;
using namespace clutterest::nn;

namespace dense_kernel_test {

Matrix random_matrix(Eigen::Index r, Eigen::Index c, std::uint64_t seed) {
  Rng rng(seed);
  Matrix m(r, c);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.uniform(-1.0, 1.0));
  return m;
}

// Every output against a double-precision W x + b and ReLU, within float rounding of its terms;
// and each point's outputs bit-identical to those of the point run alone (no tile dependence).
template <class B>
void check_backend() {
  for (const Eigen::Index out : {16, 32, 48, 64, 128})
    for (const Eigen::Index in : {1, 3, 4, 17, 64})
      for (const Eigen::Index n : {1, 5, 6, 7, 13, 40}) {
        INFO("out " << out << ", in " << in << ", n " << n);
        const std::uint64_t seed = static_cast<std::uint64_t>(1000 * out + 10 * in + n);
        const Matrix W = random_matrix(out, in, seed), X = random_matrix(in, n, seed + 1);
        const Matrix b = random_matrix(out, 1, seed + 2);
        Matrix Y(out, n);
        REQUIRE(kernel::dense_relu_supports<B>(out, W.data(), b.data(), Y.data()));
        kernel::dense_relu<B>(W.data(), b.data(), X.data(), Y.data(), out, in, n);
        const Eigen::MatrixXd z = (W.cast<double>() * X.cast<double>()).colwise() + b.col(0).cast<double>();
        const Eigen::MatrixXd scale =
            (W.cast<double>().cwiseAbs() * X.cast<double>().cwiseAbs()).colwise() + b.col(0).cast<double>().cwiseAbs();
        double worst = 0.0;
        for (Eigen::Index j = 0; j < n; ++j)
          for (Eigen::Index i = 0; i < out; ++i) {
            const double want = std::max(z(i, j), 0.0);
            worst = std::max(worst, std::abs(Y(i, j) - want) / (scale(i, j) + 1e-30));
            if (z(i, j) < -1e-5 * scale(i, j)) REQUIRE(Y(i, j) == 0.0f);
            REQUIRE(!std::signbit(Y(i, j)));  // +0, as Eigen's cwiseMax(0)
          }
        CHECK(worst <= 4e-7 * static_cast<double>(in + 1));
        for (Eigen::Index j = 0; j < n; j += 3) {
          Matrix y(out, 1);
          const Matrix x = X.col(j);
          kernel::dense_relu<B>(W.data(), b.data(), x.data(), y.data(), out, in, 1);
          REQUIRE(y.col(0) == Y.col(j));
        }
      }
}

}  // namespace dense_kernel_test

TEST_CASE("dense_relu matches W x + b and ReLU (TrainBest backend)", "[nn][kernel]") {
  dense_kernel_test::check_backend<kernel::TrainBest>();
}

TEST_CASE("dense_relu matches W x + b and ReLU (Portable backend)", "[nn][kernel]") {
  dense_kernel_test::check_backend<kernel::Portable>();
}

#if defined(__AVX2__) && defined(__FMA__)
TEST_CASE("dense_relu matches W x + b and ReLU (Avx2Pair backend)", "[nn][kernel]") {
  dense_kernel_test::check_backend<kernel::Avx2Pair>();
}
#endif

TEST_CASE("dense_relu refuses outputs that are not whole vectors and unaligned buffers", "[nn][kernel]") {
  using B = kernel::TrainBest;
  const Matrix W = dense_kernel_test::random_matrix(32, 8, 1), b = dense_kernel_test::random_matrix(32, 1, 2);
  Matrix Y(32, 4);
  CHECK(kernel::dense_relu_supports<B>(32, W.data(), b.data(), Y.data()));
  CHECK_FALSE(kernel::dense_relu_supports<B>(0, W.data(), b.data(), Y.data()));
  CHECK_FALSE(kernel::dense_relu_supports<B>(B::lanes + 8, W.data(), b.data(), Y.data()));
  if (alignof(B::V) > alignof(float)) {
    CHECK_FALSE(kernel::dense_relu_supports<B>(32, W.data() + 1, b.data(), Y.data()));
    CHECK_FALSE(kernel::dense_relu_supports<B>(32, W.data(), b.data() + 1, Y.data()));
    CHECK_FALSE(kernel::dense_relu_supports<B>(32, W.data(), b.data(), Y.data() + 1));
  }
}

TEST_CASE("the point encoder's fused layers give the default path's features", "[nn][kernel]") {
  PointEncoderArchitecture a;
  a.in_channels = 4;
  a.widths = {32, 64, 24};  // the last layer is not whole vectors: the default path runs it
  PointEncoder enc(a, 5);
  for (std::size_t k = 0; k < enc.layers.size(); ++k)  // off 0, where a sum from the bias is Eigen's sum
    enc.layers[k].b.value = dense_kernel_test::random_matrix(enc.layers[k].out(), 1, 20 + k);
  const Matrix X = dense_kernel_test::random_matrix(4, 300, 9);
  const std::vector<Eigen::Index> offsets{0, 100, 130, 300};
  PointEncoderCache plain, fused;
  const Matrix F = enc.forward(X, offsets, plain), G = enc.forward(X, offsets, fused, true);
  REQUIRE(G.rows() == 24);
  REQUIRE(G.cols() == 3);
  CHECK((F - G).cwiseAbs().maxCoeff() <= 1e-5f * F.cwiseAbs().maxCoeff());
  for (std::size_t k = 1; k < plain.act.size(); ++k)
    CHECK((plain.act[k] - fused.act[k]).cwiseAbs().maxCoeff() <= 1e-5f * plain.act[k].cwiseAbs().maxCoeff());
  CHECK(plain.act[2] != fused.act[2]);  // the kernel ran: its sums differ in the last bits
}
