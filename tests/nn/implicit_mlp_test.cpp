#include "clutterest/nn/implicit_mlp.hpp"

#include <catch2/catch.hpp>

#include "gradcheck.hpp"

using namespace clutterest;
using namespace clutterest::nn;

TEST_CASE("implicit parameter layout of the HyperPCR MLP", "[nn]") {
  ImplicitArchitecture a;
  CHECK(a.parameter_count() == 2370);
  CHECK(a.w_offset(1) == 3 * 32 + 32 + 32);
  CHECK(a.s_offset(3) == a.w_offset(3) + 32);
  CHECK(a.b_offset(3) == 2369);
}

TEST_CASE("implicit forward follows x = (x W) * s + b with LeakyReLU and sigmoid", "[nn]") {
  ImplicitArchitecture a;
  a.widths = {3, 2, 1};
  Vector p(a.parameter_count());
  // W1 (3 x 2, row-major), s1, b1, W2 (2 x 1), s2, b2
  p << 1, -1, 0, 2, 0, 0, /*s1*/ 2, 1, /*b1*/ 0.5f, 0, /*W2*/ 1, 1, /*s2*/ 0.5f, /*b2*/ -0.25f;
  Matrix X(3, 1);
  X << 1, 1, 5;
  ImplicitCache c;
  implicit_forward(a, p.data(), X, c);
  // xW = (1, 1); * s = (2, 1); + b = (2.5, 1); leaky -> same; layer 2: 3.5 * 0.5 - 0.25 = 1.5
  CHECK(c.logit(0) == Approx(1.5f));
  CHECK(c.g(0) == Approx(sigmoid(1.5f)));
  X << -1, 1, 0;  // xW = (-1, -3) -> (-2, -3) + b -> (-1.5, -3) -> leaky (-0.3, -0.6)
  implicit_forward(a, p.data(), X, c);
  CHECK(c.logit(0) == Approx(2.7f * 0.5f - 0.25f));
}

TEST_CASE("implicit backward matches finite differences (inputs and parameters)", "[nn][gradient]") {
  ImplicitArchitecture a;
  Vector p = random_implicit_parameters(a, 11, 0.2f);
  Matrix X = gradcheck::random_matrix(3, 17, 12, 0.4);
  const Eigen::RowVectorXf R = gradcheck::random_matrix(1, 17, 13);
  ImplicitCache c;
  auto loss = [&] {
    ImplicitCache cc;
    implicit_forward(a, p.data(), X, cc);
    return gradcheck::dot(R, cc.g);
  };
  implicit_forward(a, p.data(), X, c);
  Vector dp = Vector::Zero(p.size());
  Matrix dX;
  implicit_backward(a, p.data(), c, logit_gradient(R, c.g), dp.data(), &dX);
  CHECK(gradcheck::relative_error(loss, X.data(), dX.data(), X.size(), 1e-3f, 1000) < 2e-2);
  CHECK(gradcheck::relative_error(loss, p.data(), dp.data(), p.size(), 1e-3f, 400) < 2e-2);
  // Every parameter block is exercised, including s and b of every layer.
  for (int l = 0; l < a.layers(); ++l) {
    CHECK(gradcheck::relative_error(loss, p.data() + a.s_offset(l), dp.data() + a.s_offset(l), 2 * a.out(l)) < 2e-2);
  }
}

TEST_CASE("implicit forward rejects a wrong input size", "[nn]") {
  ImplicitArchitecture a;
  const Vector p = random_implicit_parameters(a, 1);
  ImplicitCache c;
  CHECK_THROWS_AS(implicit_forward(a, p.data(), Matrix::Zero(2, 4), c), Error);
}
