#pragma once
// The HyperPCR-style implicit MLP g: R^3 -> [0, 1] whose parameters are supplied per object by a
// hyper-network (docs/method.md step 3): layers 3 -> 32 -> 32 -> 32 -> 1, each
//   x_l = (x_{l-1} W_l) * s_l + b_l        (row-vector convention, W_l is in x out)
// with LeakyReLU(0.2) between layers and a sigmoid at the end.
//
// Parameter layout (one flat float vector per object, the hyper-network's output column):
// for each layer l in order, W_l (in_l x out_l, ROW-MAJOR: W_l[i][j] at offset i * out_l + j),
// then s_l (out_l), then b_l (out_l). For 3-32-32-32-1 that is 2176 + 97 + 97 = 2370 floats.
//
// This file holds the reference implementation with Eigen, batched over query points (one point
// per column), with backward passes into the parameters and the inputs, used by training and as
// the reference of the optimised kernel (nn/implicit_kernel.hpp).

#include <Eigen/Core>

#include <string>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/nn/layers.hpp"

namespace clutterest::nn {

/// Widths of the implicit MLP, input first, output last.
struct ImplicitArchitecture {
  std::vector<int> widths{3, 32, 32, 32, 1};
  float leaky_slope = 0.2f;

  int layers() const { return static_cast<int>(widths.size()) - 1; }
  int in(int l) const { return widths[static_cast<std::size_t>(l)]; }
  int out(int l) const { return widths[static_cast<std::size_t>(l) + 1]; }

  /// Offset of W_l in the flat parameter vector; s_l and b_l follow it.
  Eigen::Index w_offset(int l) const {
    Eigen::Index o = 0;
    for (int k = 0; k < l; ++k) o += static_cast<Eigen::Index>(in(k) + 2) * out(k);
    return o;
  }
  Eigen::Index s_offset(int l) const { return w_offset(l) + static_cast<Eigen::Index>(in(l)) * out(l); }
  Eigen::Index b_offset(int l) const { return s_offset(l) + out(l); }
  Eigen::Index parameter_count() const { return w_offset(layers()); }

  void validate() const {
    CLUTTEREST_CHECK(widths.size() >= 2, "implicit architecture needs at least one layer");
    for (int w : widths) CLUTTEREST_CHECK(w > 0, "implicit architecture: widths must be positive");
    CLUTTEREST_CHECK(widths.back() == 1,
                     "implicit architecture: the output width must be 1, got " + std::to_string(widths.back()));
    CLUTTEREST_CHECK(leaky_slope >= 0.0f && leaky_slope < 1.0f, "implicit architecture: leaky slope must be in [0, 1)");
  }
  bool operator==(const ImplicitArchitecture&) const = default;
};

/// Intermediate values of one forward pass, kept for the backward pass.
struct ImplicitCache {
  std::vector<Matrix> input;  ///< input of layer l (in_l x Q); input[0] is the query batch
  std::vector<Matrix> pre;    ///< u_l = W_l^T x_{l-1} before scale and bias (out_l x Q)
  Matrix hidden_out;          ///< scratch
  Eigen::RowVectorXf logit;   ///< last layer's output before the sigmoid (1 x Q)
  Eigen::RowVectorXf g;       ///< confidences sigmoid(logit) (1 x Q)
};

namespace detail {
using RowMajorMap = Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
using RowMajorMutMap = Eigen::Map<Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
}  // namespace detail

/// Forward pass of the implicit MLP with parameters `params` (layout above) over the query
/// points X (in_0 x Q). Confidences land in cache.g.
CLUTTEREST_INLINE void implicit_forward(const ImplicitArchitecture& a, const float* params,
                                        const Eigen::Ref<const Matrix>& X, ImplicitCache& c)
#if CLUTTEREST_DEFINE
{
  CLUTTEREST_CHECK(X.rows() == a.in(0), "implicit_forward: queries have " + std::to_string(X.rows()) +
                                            " rows, the network takes " + std::to_string(a.in(0)));
  const int L = a.layers();
  c.input.resize(static_cast<std::size_t>(L));
  c.pre.resize(static_cast<std::size_t>(L));
  c.input[0] = X;
  for (int l = 0; l < L; ++l) {
    const auto W = detail::RowMajorMap(params + a.w_offset(l), a.in(l), a.out(l));
    const auto s = Eigen::Map<const Vector>(params + a.s_offset(l), a.out(l));
    const auto b = Eigen::Map<const Vector>(params + a.b_offset(l), a.out(l));
    Matrix& u = c.pre[static_cast<std::size_t>(l)];
    u.noalias() = W.transpose() * c.input[static_cast<std::size_t>(l)];
    Matrix& z = (l + 1 < L) ? c.input[static_cast<std::size_t>(l) + 1] : c.hidden_out;
    z = (u.array().colwise() * s.array()).colwise() + b.array();
    if (l + 1 < L) {
      leaky_relu_inplace(z, a.leaky_slope);
    }
  }
  c.logit = c.hidden_out.row(0);
  c.g = c.logit.unaryExpr([](float z) { return sigmoid(z); });
}
#else
    ;
#endif

/// dL/dlogit from dL/dg and the confidences: dg * g * (1 - g).
inline Eigen::RowVectorXf logit_gradient(const Eigen::RowVectorXf& dg, const Eigen::RowVectorXf& g) {
  return (dg.array() * (1.0f - g.array()) * g.array()).matrix();
}

/// Backward pass from dL/dlogit (1 x Q). Accumulates dL/dparams into `dparams` (same layout as
/// params; may be null) and writes dL/dX (in_0 x Q) into `dX` (may be null).
/// For a loss on g, pass logit_gradient(dL/dg, cache.g); a BCE loss on logits gives g - y directly.
CLUTTEREST_INLINE void implicit_backward(const ImplicitArchitecture& a, const float* params, const ImplicitCache& c,
                                         const Eigen::RowVectorXf& dlogit, float* dparams, Matrix* dX)
#if CLUTTEREST_DEFINE
{
  const int L = a.layers();
  CLUTTEREST_CHECK(static_cast<int>(c.pre.size()) == L && dlogit.size() == c.g.size(),
                   "implicit_backward: cache and gradient do not match the forward pass");
  Matrix dz = dlogit;  // dL/dz_l, out_l x Q
  Matrix du, dx;
  for (int l = L - 1; l >= 0; --l) {
    const auto W = detail::RowMajorMap(params + a.w_offset(l), a.in(l), a.out(l));
    const auto s = Eigen::Map<const Vector>(params + a.s_offset(l), a.out(l));
    const Matrix& x = c.input[static_cast<std::size_t>(l)];
    const Matrix& u = c.pre[static_cast<std::size_t>(l)];
    du = dz.array().colwise() * s.array();
    if (dparams) {
      auto dW = detail::RowMajorMutMap(dparams + a.w_offset(l), a.in(l), a.out(l));
      auto ds = Eigen::Map<Vector>(dparams + a.s_offset(l), a.out(l));
      auto db = Eigen::Map<Vector>(dparams + a.b_offset(l), a.out(l));
      dW.noalias() += x * du.transpose();
      ds += (dz.array() * u.array()).rowwise().sum().matrix();
      db += dz.rowwise().sum();
    }
    if (l == 0 && !dX) break;
    dx.noalias() = W * du;  // in_l x Q
    if (l == 0) {
      *dX = dx;
    } else {
      leaky_relu_backward_inplace(dx, x, a.leaky_slope);  // x = leaky(z_{l-1})
      dz.swap(dx);
    }
  }
}
#else
    ;
#endif

/// Parameters of a plain (non-hyper) implicit MLP with HyperPCR-like initialisation, for tests
/// and benchmarks: W ~ N(0, 2 / in), s = 1, b ~ N(0, bias_std^2). Seeded.
CLUTTEREST_INLINE Vector random_implicit_parameters(const ImplicitArchitecture& a, std::uint64_t seed,
                                                    float bias_std = 0.1f)
#if CLUTTEREST_DEFINE
{
  a.validate();
  Rng rng(seed);
  Vector p(a.parameter_count());
  for (int l = 0; l < a.layers(); ++l) {
    const double std = std::sqrt(2.0 / a.in(l));
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(a.in(l)) * a.out(l); ++i)
      p[a.w_offset(l) + i] = static_cast<float>(rng.normal(0.0, std));
    for (int j = 0; j < a.out(l); ++j) {
      p[a.s_offset(l) + j] = 1.0f;
      p[a.b_offset(l) + j] = static_cast<float>(rng.normal(0.0, bias_std));
    }
  }
  return p;
}
#else
    ;
#endif

}  // namespace clutterest::nn
