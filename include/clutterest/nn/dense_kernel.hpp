#pragma once
// Y = relu(W X + b) of a dense layer over the columns of X in one pass: the point encoder's
// per-point layers in training (nn/point_encoder.hpp), where a GEMM, a bias pass and a ReLU pass
// over every point's activations were most of the encoder's forward time. Column-major as
// nn::Matrix: W is out x in, X in x n, Y out x n. A register tile holds `rows` vectors of
// outputs (consecutive units) of `cols` points; each input k loads `rows` vectors of column k of
// W (a layer's W stays in L1 at the networks' widths), broadcasts x_k of each point and issues
// rows x cols FMAs. Every output sums its inputs in order from the bias, so a point's outputs do
// not depend on which points share its tile.

#include <Eigen/Core>

#include <cstdint>

#include "clutterest/nn/implicit_train_kernel.hpp"

namespace clutterest::nn::kernel {

/// Tile per backend: rows x cols accumulator vectors (Avx512: 12 of 32 registers; a 16-float
/// vector in two 8-float registers: 12 of 16).
template <class B>
struct DenseTiles {
  static constexpr int rows = 2, cols = 6;
};
#if !defined(__AVX512F__)
template <>
struct DenseTiles<TrainBest> {
  static constexpr int rows = 1, cols = 6;
};
#endif

/// Whether dense_relu<B> takes this layer: outputs a whole number of vectors, and W, b and Y
/// aligned to the backend's vectors (Eigen's heap is, for the vectors of the target it was
/// compiled for).
template <class B>
bool dense_relu_supports(Eigen::Index out, const float* W, const float* b, const float* Y) {
  constexpr std::uintptr_t a = alignof(typename B::V);
  auto aligned = [&](const float* p) { return reinterpret_cast<std::uintptr_t>(p) % a == 0; };
  return out > 0 && out % B::lanes == 0 && aligned(W) && aligned(b) && aligned(Y);
}

namespace detail {
template <class B, int R, int C>
inline void dense_relu_tile(const float* W, const float* b, const float* X, float* Y, Eigen::Index out, Eigen::Index in,
                            Eigen::Index r0, Eigen::Index j) {
  using V = typename B::V;
  constexpr int L = B::lanes;
  V acc[R][C];
  for (int r = 0; r < R; ++r) {
    const V bias = B::load(b + r0 + L * r);
    for (int c = 0; c < C; ++c) acc[r][c] = bias;
  }
  const float* x = X + j * in;
  for (Eigen::Index k = 0; k < in; ++k) {
    V w[R];
    for (int r = 0; r < R; ++r) w[r] = B::load(W + k * out + r0 + L * r);
    for (int c = 0; c < C; ++c) {
      const V xv = B::set1(x[c * in + k]);
      for (int r = 0; r < R; ++r) acc[r][c] = B::fma(w[r], xv, acc[r][c]);
    }
  }
  for (int c = 0; c < C; ++c)
    for (int r = 0; r < R; ++r) B::store(Y + (j + c) * out + r0 + L * r, B::relu(acc[r][c]));
}

template <class B, int R>
inline void dense_relu_rows(const float* W, const float* b, const float* X, float* Y, Eigen::Index out, Eigen::Index in,
                            Eigen::Index n, Eigen::Index r0) {
  constexpr int C = DenseTiles<B>::cols;
  Eigen::Index j = 0;
  for (; j + C <= n; j += C) dense_relu_tile<B, R, C>(W, b, X, Y, out, in, r0, j);
  for (; j < n; ++j) dense_relu_tile<B, R, 1>(W, b, X, Y, out, in, r0, j);
}
}  // namespace detail

/// Y = relu(W X + b); Y must hold out x n floats. Call only where dense_relu_supports<B> holds.
template <class B>
void dense_relu(const float* W, const float* b, const float* X, float* Y, Eigen::Index out, Eigen::Index in,
                Eigen::Index n) {
  constexpr int R = DenseTiles<B>::rows, L = B::lanes;
  Eigen::Index r0 = 0;
  for (; r0 + R * L <= out; r0 += R * L) detail::dense_relu_rows<B, R>(W, b, X, Y, out, in, n, r0);
  for (; r0 < out; r0 += L) detail::dense_relu_rows<B, 1>(W, b, X, Y, out, in, n, r0);
}

}  // namespace clutterest::nn::kernel
