#pragma once
// ProposalOptimizer policies (docs/architecture.md): one update of a batch of proposals given the
// gradient of the loss with respect to them. Each policy has Settings, a State made by
// init(proposals) and step(state, proposals, gradient), which allocates nothing.

#include <cmath>
#include <concepts>
#include <cstddef>
#include <string_view>
#include <variant>
#include <vector>

#include "clutterest/core/choice.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/nn/adam.hpp"

namespace clutterest {

template <class O>
concept ProposalOptimizer = requires(const O o, typename O::State& s, Cloud& x, const Cloud& g) {
  { o.init(x) } -> std::same_as<typename O::State>;
  o.step(s, x, g);
};

/// An optimiser whose state can follow a subset of the proposals (ProposalRefiner's convergence
/// skipping): compact(state, keep) keeps the state of proposals keep[0], keep[1], ... in that order.
template <class O>
concept CompactableOptimizer = ProposalOptimizer<O> &&
    requires(const O o, typename O::State& s, const std::vector<Eigen::Index>& keep) {
  o.compact(s, keep);
};

namespace detail {
inline Cloud gather_columns(const Cloud& c, const std::vector<Eigen::Index>& keep) {
  Cloud out(c.rows(), static_cast<Eigen::Index>(keep.size()));
  for (std::size_t j = 0; j < keep.size(); ++j) out.col(static_cast<Eigen::Index>(j)) = c.col(keep[j]);
  return out;
}
}  // namespace detail

/// Adam on the proposals (the paper: lr 0.1). Same arithmetic as nn::Adam and PyTorch.
struct AdamOptimizer {
  static constexpr std::string_view name = "adam";  ///< its name in a Choice (core/choice.hpp)
  struct Settings {
    float lr = 0.1f;
    float beta1 = 0.9f;
    float beta2 = 0.999f;
    float eps = 1e-8f;
  };
  struct State {
    Cloud m, v;
    long t = 0;
  };
  Settings settings;

  nn::AdamSettings adam_settings() const {
    nn::AdamSettings a;
    a.lr = settings.lr;
    a.beta1 = settings.beta1;
    a.beta2 = settings.beta2;
    a.eps = settings.eps;
    return a;
  }
  State init(const Cloud& x) const {
    nn::check_adam_settings(adam_settings());
    return {Cloud::Zero(3, x.cols()), Cloud::Zero(3, x.cols()), 0};
  }
  void step(State& s, Cloud& x, const Cloud& g) const {
    const nn::AdamSettings a = adam_settings();
    ++s.t;
    nn::adam_update(x.data(), g.data(), s.m.data(), s.v.data(), static_cast<std::size_t>(x.size()), a,
                    nn::adam_step_constants(a, s.t));
  }
  void compact(State& s, const std::vector<Eigen::Index>& keep) const {
    s.m = detail::gather_columns(s.m, keep);
    s.v = detail::gather_columns(s.v, keep);
  }
};

/// Plain gradient descent: x -= lr * g.
struct GradientDescent {
  static constexpr std::string_view name = "gd";  ///< its name in a Choice (core/choice.hpp)
  struct Settings {
    float lr = 0.01f;
  };
  struct State {};
  Settings settings;

  State init(const Cloud&) const {
    CLUTTEREST_CHECK(settings.lr > 0.0f, "GradientDescent: lr must be positive");
    return {};
  }
  void step(State&, Cloud& x, const Cloud& g) const { x -= settings.lr * g; }
  void compact(State&, const std::vector<Eigen::Index>&) const {}
};

/// Heavy-ball momentum: v = mu v + g; x -= lr * v (PyTorch's SGD with momentum, dampening 0).
struct MomentumDescent {
  static constexpr std::string_view name = "momentum";  ///< its name in a Choice (core/choice.hpp)
  struct Settings {
    float lr = 0.01f;
    float momentum = 0.9f;
  };
  struct State {
    Cloud velocity;
    long t = 0;
  };
  Settings settings;

  State init(const Cloud& x) const {
    CLUTTEREST_CHECK(settings.lr > 0.0f, "MomentumDescent: lr must be positive");
    CLUTTEREST_CHECK(settings.momentum >= 0.0f && settings.momentum < 1.0f,
                     "MomentumDescent: momentum must be in [0, 1)");
    return {Cloud::Zero(3, x.cols()), 0};
  }
  void step(State& s, Cloud& x, const Cloud& g) const {
    if (s.t++ == 0) {
      s.velocity = g;  // PyTorch initialises the buffer with the first gradient
    } else {
      s.velocity = settings.momentum * s.velocity + g;
    }
    x -= settings.lr * s.velocity;
  }
  void compact(State& s, const std::vector<Eigen::Index>& keep) const {
    if (s.t > 0) s.velocity = detail::gather_columns(s.velocity, keep);
  }
};

/// A run-time choice of optimiser (core/choice.hpp). Its State holds the chosen policy's; the
/// arithmetic is the chosen policy's own (the same results as using it directly).
template <CompactableOptimizer... Ts>
struct OptimizerChoice : Choice<Ts...> {
  using Choice<Ts...>::Choice;
  using State = std::variant<typename Ts::State...>;

  State init(const Cloud& x) const {
    return this->visit([&](const auto& o) -> State { return State(o.init(x)); });
  }
  void step(State& s, Cloud& x, const Cloud& g) const {
    this->visit([&](const auto& o) { o.step(state_of(o, s), x, g); });
  }
  void compact(State& s, const std::vector<Eigen::Index>& keep) const {
    this->visit([&](const auto& o) { o.compact(state_of(o, s), keep); });
  }

 private:
  template <class O>
  static typename O::State& state_of(const O&, State& s) {
    auto* p = std::get_if<typename O::State>(&s);
    CLUTTEREST_CHECK(p != nullptr,
                     "OptimizerChoice: the state was made by another optimiser than '" + std::string(O::name) + "'");
    return *p;
  }
};

/// Sets the step size of an optimiser: every policy here has one; a choice sets its chosen one.
template <class O>
void set_learning_rate(O& o, float lr) {
  if constexpr (requires { o.settings.lr; }) {
    o.settings.lr = lr;
  } else {
    std::visit([&](auto& p) { set_learning_rate(p, lr); }, o.policy);
  }
}

/// The step size of an optimiser (a choice: its chosen one's).
template <class O>
float learning_rate(const O& o) {
  if constexpr (requires { o.settings.lr; }) {
    return o.settings.lr;
  } else {
    return std::visit([](const auto& p) { return learning_rate(p); }, o.policy);
  }
}

}  // namespace clutterest
