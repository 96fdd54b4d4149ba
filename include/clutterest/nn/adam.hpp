#pragma once
// Adam (Kingma & Ba 2015) for network parameters, and the element-wise update shared with the
// proposal optimiser (refine/optimizers.hpp). The arithmetic follows PyTorch's single-tensor
// Adam (torch/optim/adam.py, 1.13) operation for operation:
//   m = beta1 m + (1 - beta1) g;  v = beta2 v + (1 - beta2) g^2
//   x -= (lr / (1 - beta1^t)) * m / (sqrt(v) / sqrt(1 - beta2^t) + eps)
// with the bias corrections computed in double, as Python does.

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

#include "clutterest/core/error.hpp"
#include "clutterest/nn/layers.hpp"

namespace clutterest::nn {

struct AdamSettings {
  float lr = 1e-3f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float eps = 1e-8f;
  float weight_decay = 0.0f;  ///< L2 penalty added to the gradient (PyTorch's Adam weight_decay)
};

inline void check_adam_settings(const AdamSettings& s) {
  CLUTTEREST_CHECK(s.lr > 0.0f && std::isfinite(s.lr), "Adam: lr must be positive and finite");
  CLUTTEREST_CHECK(s.beta1 >= 0.0f && s.beta1 < 1.0f, "Adam: beta1 must be in [0, 1)");
  CLUTTEREST_CHECK(s.beta2 >= 0.0f && s.beta2 < 1.0f, "Adam: beta2 must be in [0, 1)");
  CLUTTEREST_CHECK(s.eps > 0.0f, "Adam: eps must be positive");
  CLUTTEREST_CHECK(s.weight_decay >= 0.0f, "Adam: weight_decay must be >= 0");
}

/// The per-step constants of Adam step number t (t >= 1).
struct AdamStepConstants {
  float step_size;   ///< lr / (1 - beta1^t)
  float bias2_sqrt;  ///< sqrt(1 - beta2^t)
};
inline AdamStepConstants adam_step_constants(const AdamSettings& s, long t) {
  const double bc1 = 1.0 - std::pow(static_cast<double>(s.beta1), static_cast<double>(t));
  const double bc2 = 1.0 - std::pow(static_cast<double>(s.beta2), static_cast<double>(t));
  return {static_cast<float>(static_cast<double>(s.lr) / bc1), static_cast<float>(std::sqrt(bc2))};
}

/// One Adam update of n elements in place (x, m, v), gradient g.
namespace detail {
/// a * b + c, rounded once where the target has FMA, as the vector path of adam_update does.
inline float fused(float a, float b, float c) {
#if defined(__FMA__)
  return std::fma(a, b, c);
#else
  return a * b + c;
#endif
}
}  // namespace detail

inline void adam_update(float* x, const float* g, float* m, float* v, std::size_t n, const AdamSettings& s,
                        const AdamStepConstants& c) {
  const float b1 = s.beta1, b2 = s.beta2, a1 = 1.0f - s.beta1, a2 = 1.0f - s.beta2;
  const float wd = s.weight_decay;
  std::size_t i = 0;
#if defined(__AVX2__) && defined(__FMA__)
  // 8 at a time; the same roundings as the scalar loop below, so that an element's result does
  // not depend on where it sits (the refiner compacts its proposals).
  const __m256 vb1 = _mm256_set1_ps(b1), vb2 = _mm256_set1_ps(b2), va1 = _mm256_set1_ps(a1), va2 = _mm256_set1_ps(a2),
               vwd = _mm256_set1_ps(wd), vstep = _mm256_set1_ps(c.step_size), vbias2 = _mm256_set1_ps(c.bias2_sqrt),
               veps = _mm256_set1_ps(s.eps);
  for (; i + 8 <= n; i += 8) {
    const __m256 xi = _mm256_loadu_ps(x + i);
    __m256 gi = _mm256_loadu_ps(g + i);
    if (wd != 0.0f) gi = _mm256_fmadd_ps(vwd, xi, gi);
    const __m256 mi = _mm256_fmadd_ps(_mm256_loadu_ps(m + i), vb1, _mm256_mul_ps(gi, va1));
    const __m256 vi = _mm256_fmadd_ps(_mm256_loadu_ps(v + i), vb2, _mm256_mul_ps(_mm256_mul_ps(gi, gi), va2));
    const __m256 denom = _mm256_add_ps(_mm256_div_ps(_mm256_sqrt_ps(vi), vbias2), veps);
    _mm256_storeu_ps(m + i, mi);
    _mm256_storeu_ps(v + i, vi);
    _mm256_storeu_ps(x + i, _mm256_fnmadd_ps(vstep, _mm256_div_ps(mi, denom), xi));
  }
#endif
  for (; i < n; ++i) {
    const float gi = wd != 0.0f ? detail::fused(wd, x[i], g[i]) : g[i];
    m[i] = detail::fused(m[i], b1, gi * a1);
    v[i] = detail::fused(v[i], b2, gi * gi * a2);
    const float denom = std::sqrt(v[i]) / c.bias2_sqrt + s.eps;
    x[i] = detail::fused(-c.step_size, m[i] / denom, x[i]);
  }
}

/// Adam over a list of parameters (as collected by the modules' `parameters()`).
class Adam {
 public:
  AdamSettings settings;

  Adam() = default;
  Adam(std::vector<NamedTensor> params, AdamSettings s) : settings(s), params_(std::move(params)) {
    check_adam_settings(settings);
    for (const auto& p : params_) {
      CLUTTEREST_CHECK(p.tensor != nullptr, "Adam: parameter '" + p.name + "' is null");
      m_.push_back(Matrix::Zero(p.tensor->value.rows(), p.tensor->value.cols()));
      v_.push_back(Matrix::Zero(p.tensor->value.rows(), p.tensor->value.cols()));
    }
  }

  /// Applies one step using the gradients currently accumulated in the tensors.
  void step() {
    check_adam_settings(settings);
    ++t_;
    const AdamStepConstants c = adam_step_constants(settings, t_);
    for (std::size_t k = 0; k < params_.size(); ++k) {
      Tensor& p = *params_[k].tensor;
      CLUTTEREST_CHECK(p.grad.size() == p.value.size(),
                       "Adam: gradient of '" + params_[k].name + "' has the wrong size");
      adam_update(p.value.data(), p.grad.data(), m_[k].data(), v_[k].data(), static_cast<std::size_t>(p.value.size()),
                  settings, c);
    }
  }
  void zero_grad() {
    for (auto& p : params_) p.tensor->zero_grad();
  }
  long steps() const { return t_; }
  const std::vector<NamedTensor>& parameters() const { return params_; }

 private:
  std::vector<NamedTensor> params_;
  std::vector<Matrix> m_, v_;
  long t_ = 0;
};

}  // namespace clutterest::nn
