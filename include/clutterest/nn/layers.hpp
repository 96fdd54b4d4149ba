#pragma once
// Batched dense layers and activations with forward and backward passes.
//
// Batches are column-major: one sample per column, so a batch of N samples with C channels is a
// C x N Eigen matrix (the same convention as Cloud). A Dense layer computes Y = W X + b with
// W of shape out x in. Backward passes accumulate parameter gradients into Tensor::grad (call
// zero_grad() between steps) and return the gradient with respect to the input.

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"

namespace clutterest::nn {

using Matrix = Eigen::MatrixXf;  ///< column-major float matrix: channels x samples
using Vector = Eigen::VectorXf;

/// A trainable parameter: its value and the gradient accumulated by backward passes.
struct Tensor {
  Matrix value;
  Matrix grad;

  Tensor() = default;
  Tensor(Eigen::Index rows, Eigen::Index cols) : value(Matrix::Zero(rows, cols)), grad(Matrix::Zero(rows, cols)) {}
  void zero_grad() { grad.setZero(value.rows(), value.cols()); }
  Eigen::Index size() const { return value.size(); }
};

/// A named reference to a parameter, as listed by modules for optimisers and model files.
struct NamedTensor {
  std::string name;
  Tensor* tensor = nullptr;
};

// ---- activations (element-wise) ----------------------------------------------------------------

/// LeakyReLU: z > 0 ? z : slope * z (slope in [0, 1)).
inline float leaky_relu(float z, float slope) { return z > 0.0f ? z : slope * z; }
/// Its derivative, written in terms of the output h = leaky_relu(z) (h > 0 exactly when z > 0).
inline float leaky_relu_grad_from_output(float h, float slope) { return h > 0.0f ? 1.0f : slope; }
/// Logistic sigmoid 1 / (1 + exp(-z)).
inline float sigmoid(float z) { return 1.0f / (1.0f + std::exp(-z)); }

/// In place: x = leaky_relu(x).
template <class Derived>
void leaky_relu_inplace(Eigen::DenseBase<Derived>& x, float slope) {
  x = x.derived().unaryExpr([slope](float z) { return leaky_relu(z, slope); });
}
/// In place: dx *= leaky_relu'(z), given the activation output h.
template <class D1, class D2>
void leaky_relu_backward_inplace(Eigen::DenseBase<D1>& d, const Eigen::DenseBase<D2>& h, float slope) {
  d = d.derived().binaryExpr(h.derived(), [slope](float g, float out) { return out > 0.0f ? g : g * slope; });
}
template <class Derived>
void relu_inplace(Eigen::DenseBase<Derived>& x) {
  x = x.derived().cwiseMax(0.0f);
}
template <class D1, class D2>
void relu_backward_inplace(Eigen::DenseBase<D1>& d, const Eigen::DenseBase<D2>& h) {
  d = d.derived().binaryExpr(h.derived(), [](float g, float out) { return out > 0.0f ? g : 0.0f; });
}
template <class Derived>
void sigmoid_inplace(Eigen::DenseBase<Derived>& x) {
  x = x.derived().unaryExpr([](float z) { return sigmoid(z); });
}
/// In place: d *= sigmoid'(z) = g (1 - g), given the output g.
template <class D1, class D2>
void sigmoid_backward_inplace(Eigen::DenseBase<D1>& d, const Eigen::DenseBase<D2>& g) {
  d = d.derived().binaryExpr(g.derived(), [](float dg, float y) { return dg * (1.0f - y) * y; });
}

// ---- dense layer -------------------------------------------------------------------------------

/// Fully connected layer Y = W X + b, batched over the columns of X.
struct Dense {
  Tensor W;  ///< out x in
  Tensor b;  ///< out x 1

  Dense() = default;
  Dense(int in, int out) : W(out, in), b(out, 1) {
    CLUTTEREST_CHECK(in > 0 && out > 0,
                     "Dense: sizes must be positive, got " + std::to_string(in) + " -> " + std::to_string(out));
  }

  int in() const { return static_cast<int>(W.value.cols()); }
  int out() const { return static_cast<int>(W.value.rows()); }

  /// Weights ~ N(0, gain^2 / in) (gain sqrt(2) suits ReLU), bias = 0. Seeded.
  void init(std::uint64_t seed, float gain = 1.41421356f);

  /// Y = W X + b.
  void forward(const Matrix& X, Matrix& Y) const;
  Matrix forward(const Matrix& X) const {
    Matrix Y;
    forward(X, Y);
    return Y;
  }

  /// Accumulates dL/dW += dY X^T and dL/db += sum over columns of dY; writes dX = W^T dY when
  /// dX is non-null.
  void backward(const Matrix& X, const Matrix& dY, Matrix* dX);

  void zero_grad() {
    W.zero_grad();
    b.zero_grad();
  }
  void collect(std::vector<NamedTensor>& out, const std::string& prefix) {
    out.push_back({prefix + ".W", &W});
    out.push_back({prefix + ".b", &b});
  }
};

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE void Dense::backward(const Matrix& X, const Matrix& dY, Matrix* dX) {
  W.grad.noalias() += dY * X.transpose();
  b.grad.col(0) += dY.rowwise().sum();
  if (dX) dX->noalias() = W.value.transpose() * dY;
}
#endif

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE void Dense::forward(const Matrix& X, Matrix& Y) const {
  Y.noalias() = W.value * X;
  Y.colwise() += b.value.col(0);
}
#endif

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE void Dense::init(std::uint64_t seed, float gain) {
  Rng rng(seed);
  const double std = gain / std::sqrt(static_cast<double>(in()));
  for (Eigen::Index i = 0; i < W.value.size(); ++i) W.value.data()[i] = static_cast<float>(rng.normal(0.0, std));
  b.value.setZero();
}
#endif

}  // namespace clutterest::nn
