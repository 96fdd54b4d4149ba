#pragma once
// PointNet-style encoder (Qi et al. 2017, without the input transforms): a shared per-point MLP
// with ReLU after every layer, then a max-pool over each object's points. Batched over objects:
// the points of all objects are the columns of one C_in x N_total matrix, and `offsets` (B + 1
// entries, offsets[0] = 0, offsets[B] = N_total) says which columns belong to object b.

#include <Eigen/Core>

#include <limits>
#include <string>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/nn/layers.hpp"
#if CLUTTEREST_DEFINE
#include "clutterest/nn/dense_kernel.hpp"  // forward()'s fused layers: its definition only
#endif

namespace clutterest::nn {

struct PointEncoderArchitecture {
  int in_channels = 3;                    ///< per-point input channels (xyz, plus optional features)
  std::vector<int> widths{64, 128, 256};  ///< per-point layer widths; the last is the feature size

  int feature_size() const { return widths.empty() ? in_channels : widths.back(); }
  void validate() const {
    CLUTTEREST_CHECK(in_channels > 0, "point encoder: in_channels must be positive");
    CLUTTEREST_CHECK(!widths.empty(), "point encoder: needs at least one layer");
    for (int w : widths) CLUTTEREST_CHECK(w > 0, "point encoder: widths must be positive");
  }
  bool operator==(const PointEncoderArchitecture&) const = default;
};

/// Offsets for B objects of n points each: {0, n, 2n, ..., Bn}.
inline std::vector<Eigen::Index> uniform_offsets(Eigen::Index objects, Eigen::Index points_each) {
  std::vector<Eigen::Index> o(static_cast<std::size_t>(objects) + 1);
  for (Eigen::Index b = 0; b <= objects; ++b) o[static_cast<std::size_t>(b)] = b * points_each;
  return o;
}

inline void check_offsets(const std::vector<Eigen::Index>& offsets, Eigen::Index columns, const std::string& who) {
  CLUTTEREST_CHECK(offsets.size() >= 2, who + ": offsets need at least 2 entries (one object)");
  CLUTTEREST_CHECK(offsets.front() == 0 && offsets.back() == columns,
                   who + ": offsets must start at 0 and end at the number of points (" + std::to_string(columns) + ")");
  for (std::size_t b = 0; b + 1 < offsets.size(); ++b)
    CLUTTEREST_CHECK(offsets[b + 1] > offsets[b],
                     who + ": object " + std::to_string(b) + " has no points (offsets must increase)");
}

struct PointEncoderCache {
  std::vector<Matrix> act;            ///< act[0] = input, act[k] = output of layer k (after ReLU)
  std::vector<Eigen::Index> offsets;  ///< object offsets of the forward pass
  Eigen::MatrixXi argmax;             ///< F x B: column of the max of feature f in object b
};

class PointEncoder {
 public:
  PointEncoderArchitecture architecture;
  std::vector<Dense> layers;

  PointEncoder() = default;
  explicit PointEncoder(const PointEncoderArchitecture& a, std::uint64_t seed = 1) : architecture(a) {
    a.validate();
    int in = a.in_channels;
    for (std::size_t k = 0; k < a.widths.size(); ++k) {
      layers.emplace_back(in, a.widths[k]);
      layers.back().init(derive_seed(seed, k));
      in = a.widths[k];
    }
  }

  /// Global features (F x B) of the objects whose points are the columns of X (C_in x N_total).
  /// `fused_layers`: each layer's W x + b and ReLU in one pass (nn/dense_kernel.hpp) where the
  /// kernel takes it; the sums run in another order than Eigen's product, so the activations
  /// differ from the default path by float rounding (training uses it; estimation does not).
  Matrix forward(const Matrix& X, const std::vector<Eigen::Index>& offsets, PointEncoderCache& c,
                 bool fused_layers = false) const;

  /// Backward from dL/dF (F x B): routes each feature's gradient to its argmax point, then
  /// through the shared MLP; accumulates parameter gradients; writes dL/dX when dX is non-null.
  /// Only the argmax points receive a gradient, so the MLP's backward runs over those columns
  /// alone (the other columns contribute exact zeros): at most F x B of the N points.
  void backward(const PointEncoderCache& c, const Matrix& dF, Matrix* dX);
  void zero_grad() {
    for (auto& l : layers) l.zero_grad();
  }
  void collect(std::vector<NamedTensor>& out, const std::string& prefix) {
    for (std::size_t k = 0; k < layers.size(); ++k) layers[k].collect(out, prefix + "." + std::to_string(k));
  }
};

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE void PointEncoder::backward(const PointEncoderCache& c, const Matrix& dF, Matrix* dX) {
  CLUTTEREST_CHECK(c.act.size() == layers.size() + 1 && dF.rows() == c.argmax.rows() && dF.cols() == c.argmax.cols(),
                   "point encoder backward: gradient does not match the forward pass");
  const Eigen::Index n = c.act.back().cols();
  std::vector<int> slot(static_cast<std::size_t>(n), -1);
  for (Eigen::Index b = 0; b < dF.cols(); ++b)
    for (Eigen::Index f = 0; f < dF.rows(); ++f) slot[static_cast<std::size_t>(c.argmax(f, b))] = 0;
  std::vector<Eigen::Index> cols;  // the argmax points, in increasing order
  for (Eigen::Index i = 0; i < n; ++i)
    if (slot[static_cast<std::size_t>(i)] == 0) {
      slot[static_cast<std::size_t>(i)] = static_cast<int>(cols.size());
      cols.push_back(i);
    }
  const Eigen::Index m = static_cast<Eigen::Index>(cols.size());
  auto gather = [&](const Matrix& a) {
    Matrix g(a.rows(), m);
    for (Eigen::Index j = 0; j < m; ++j) g.col(j) = a.col(cols[static_cast<std::size_t>(j)]);
    return g;
  };
  Matrix d = Matrix::Zero(c.act.back().rows(), m);
  for (Eigen::Index b = 0; b < dF.cols(); ++b)
    for (Eigen::Index f = 0; f < dF.rows(); ++f) d(f, slot[static_cast<std::size_t>(c.argmax(f, b))]) += dF(f, b);
  Matrix out = gather(c.act.back()), dprev;
  for (std::size_t k = layers.size(); k-- > 0;) {
    relu_backward_inplace(d, out);
    Matrix in = gather(c.act[k]);
    const bool need_input_grad = k > 0 || dX != nullptr;
    layers[k].backward(in, d, need_input_grad ? &dprev : nullptr);
    if (need_input_grad) d.swap(dprev);
    out.swap(in);
  }
  if (dX) {
    dX->setZero(c.act[0].rows(), n);
    for (Eigen::Index j = 0; j < m; ++j) dX->col(cols[static_cast<std::size_t>(j)]) = d.col(j);
  }
}
#endif

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE Matrix PointEncoder::forward(const Matrix& X, const std::vector<Eigen::Index>& offsets,
                                               PointEncoderCache& c, bool fused_layers) const {
  CLUTTEREST_CHECK(X.rows() == architecture.in_channels, "point encoder: input has " + std::to_string(X.rows()) +
                                                             " channels, the encoder takes " +
                                                             std::to_string(architecture.in_channels));
  CLUTTEREST_CHECK(X.allFinite(), "point encoder: input contains NaN or infinite values");
  check_offsets(offsets, X.cols(), "point encoder");
  c.offsets = offsets;
  c.act.resize(layers.size() + 1);
  c.act[0] = X;
  using K = kernel::TrainBest;
  for (std::size_t k = 0; k < layers.size(); ++k) {
    const Dense& l = layers[k];
    Matrix& y = c.act[k + 1];
    y.resize(l.out(), X.cols());
    if (fused_layers && kernel::dense_relu_supports<K>(l.out(), l.W.value.data(), l.b.value.data(), y.data())) {
      kernel::dense_relu<K>(l.W.value.data(), l.b.value.data(), c.act[k].data(), y.data(), l.out(), l.in(), X.cols());
      continue;
    }
    l.forward(c.act[k], y);
    relu_inplace(y);
  }
  const Matrix& H = c.act.back();
  const Eigen::Index B = static_cast<Eigen::Index>(offsets.size()) - 1;
  Matrix F(H.rows(), B);
  c.argmax.resize(H.rows(), B);
  // Max-pool, column by column (contiguous in H); ties keep the first point.
  for (Eigen::Index b = 0; b < B; ++b) {
    const Eigen::Index lo = offsets[static_cast<std::size_t>(b)];
    const Eigen::Index hi = offsets[static_cast<std::size_t>(b) + 1];
    float* best = F.col(b).data();
    int* arg = c.argmax.col(b).data();
    const Eigen::Index rows = H.rows();
    for (Eigen::Index f = 0; f < rows; ++f) best[f] = H(f, lo), arg[f] = static_cast<int>(lo);
    for (Eigen::Index i = lo + 1; i < hi; ++i) {
      const float* h = H.col(i).data();
      const int ii = static_cast<int>(i);
      for (Eigen::Index f = 0; f < rows; ++f) {
        const bool more = h[f] > best[f];
        best[f] = more ? h[f] : best[f];
        arg[f] = more ? ii : arg[f];
      }
    }
  }
  return F;
}
#endif

}  // namespace clutterest::nn
