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
  float step_size;        ///< lr / (1 - beta1^t)
  float bias2_sqrt;       ///< sqrt(1 - beta2^t)
};
inline AdamStepConstants adam_step_constants(const AdamSettings& s, long t) {
  const double bc1 = 1.0 - std::pow(static_cast<double>(s.beta1), static_cast<double>(t));
  const double bc2 = 1.0 - std::pow(static_cast<double>(s.beta2), static_cast<double>(t));
  return {static_cast<float>(static_cast<double>(s.lr) / bc1), static_cast<float>(std::sqrt(bc2))};
}

/// One Adam update of n elements in place (x, m, v), gradient g.
inline void adam_update(float* x, const float* g, float* m, float* v, std::size_t n,
                        const AdamSettings& s, const AdamStepConstants& c) {
  const float b1 = s.beta1, b2 = s.beta2, a1 = 1.0f - s.beta1, a2 = 1.0f - s.beta2;
  const float wd = s.weight_decay;
  for (std::size_t i = 0; i < n; ++i) {
    const float gi = wd != 0.0f ? g[i] + wd * x[i] : g[i];
    m[i] = m[i] * b1 + gi * a1;
    v[i] = v[i] * b2 + gi * gi * a2;
    const float denom = std::sqrt(v[i]) / c.bias2_sqrt + s.eps;
    x[i] = x[i] - c.step_size * (m[i] / denom);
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
      adam_update(p.value.data(), p.grad.data(), m_[k].data(), v_[k].data(),
                  static_cast<std::size_t>(p.value.size()), settings, c);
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
