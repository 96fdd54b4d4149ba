#include "clutterest/nn/hyper_network.hpp"

#include <catch2/catch.hpp>

#include "clutterest/nn/adam.hpp"
#include "gradcheck.hpp"

using namespace clutterest;
using namespace clutterest::nn;

namespace {
HyperNetworkArchitecture small_arch() {
  HyperNetworkArchitecture a;
  a.encoder.in_channels = 4;
  a.encoder.widths = {16, 24};
  a.trunk = {20};
  a.implicit.widths = {3, 8, 8, 1};
  return a;
}
}  // namespace

TEST_CASE("hyper-network emits one implicit parameter vector per object", "[nn]") {
  HyperNetwork net(small_arch(), 2);
  const Matrix X = gradcheck::random_matrix(4, 30, 3);
  HyperNetworkCache c;
  const Matrix P = net.forward(X, {0, 10, 30}, c);
  CHECK(P.rows() == net.architecture.implicit.parameter_count());
  CHECK(P.cols() == 2);
  CHECK(net.forward_one(X.leftCols(10)).isApprox(P.col(0)));
  // Names of every tensor, for optimisers and model files.
  const auto params = net.parameters();
  REQUIRE(params.size() == 8);
  CHECK(params.front().name == "encoder.0.W");
  CHECK(params.back().name == "head.b");
}

TEST_CASE("hyper-network + implicit backward matches finite differences end to end", "[nn][gradient]") {
  HyperNetwork net(small_arch(), 4);
  const ImplicitArchitecture& ia = net.architecture.implicit;
  Matrix X = gradcheck::random_matrix(4, 24, 5, 0.5);
  const std::vector<Eigen::Index> offsets{0, 9, 24};
  const Matrix Q = gradcheck::random_matrix(3, 13, 6, 0.3);  // queries, shared by both objects
  const Matrix R = gradcheck::random_matrix(2, 13, 7);
  auto loss = [&] {
    HyperNetworkCache c;
    const Matrix P = net.forward(X, offsets, c);
    double l = 0;
    for (int b = 0; b < 2; ++b) {
      ImplicitCache ic;
      implicit_forward(ia, P.col(b).data(), Q, ic);
      l += gradcheck::dot(R.row(b), ic.g);
    }
    return l;
  };
  HyperNetworkCache c;
  const Matrix P = net.forward(X, offsets, c);
  Matrix dP = Matrix::Zero(P.rows(), P.cols());
  for (int b = 0; b < 2; ++b) {
    ImplicitCache ic;
    implicit_forward(ia, P.col(b).data(), Q, ic);
    implicit_backward(ia, P.col(b).data(), ic, logit_gradient(R.row(b), ic.g), dP.col(b).data(), nullptr);
  }
  net.zero_grad();
  Matrix dX;
  net.backward(c, dP, &dX);
  for (const auto& p : net.parameters()) {
    INFO(p.name);
    CHECK(gradcheck::relative_error(loss, p.tensor->value.data(), p.tensor->grad.data(), p.tensor->size(), 1e-3f, 60) <
          3e-2);
  }
  CHECK(gradcheck::relative_error(loss, X.data(), dX.data(), X.size()) < 3e-2);
}

TEST_CASE("Adam on the hyper-network lowers a BCE loss", "[nn]") {
  HyperNetwork net(small_arch(), 8);
  const ImplicitArchitecture& ia = net.architecture.implicit;
  const Matrix X = gradcheck::random_matrix(4, 20, 9, 0.5);
  const Matrix Q = gradcheck::random_matrix(3, 32, 10, 0.3);
  Eigen::RowVectorXf y(32);
  for (int i = 0; i < 32; ++i) y[i] = Q(0, i) > 0 ? 1.0f : 0.0f;
  AdamSettings s;
  s.lr = 1e-2f;
  Adam adam(net.parameters(), s);
  auto bce = [&](bool train) {
    HyperNetworkCache c;
    const Matrix P = net.forward(X, {0, 20}, c);
    ImplicitCache ic;
    implicit_forward(ia, P.col(0).data(), Q, ic);
    double l = 0;
    for (int i = 0; i < 32; ++i) l -= y[i] * std::log(ic.g[i] + 1e-7) + (1 - y[i]) * std::log(1 - ic.g[i] + 1e-7);
    if (train) {
      Matrix dP = Matrix::Zero(P.rows(), 1);
      const Eigen::RowVectorXf dlogit = (ic.g - y) / 32.0f;  // BCE on logits
      implicit_backward(ia, P.col(0).data(), ic, dlogit, dP.data(), nullptr);
      adam.zero_grad();
      net.backward(c, dP);
      adam.step();
    }
    return l / 32;
  };
  const double before = bce(false);
  for (int k = 0; k < 60; ++k) bce(true);
  CHECK(bce(false) < 0.5 * before);
}
