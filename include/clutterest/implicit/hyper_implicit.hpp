#pragma once
// The learned implicit: the implicit MLP of nn/implicit_mlp.hpp with the per-object parameters
// emitted by the hyper-network. For the HyperPCR architecture (3 -> 32 x k -> 1) evaluation runs
// through the fused SIMD kernel of nn/implicit_kernel.hpp; other widths use the Eigen reference.

#include <memory>
#include <utility>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/implicit/implicit.hpp"
#include "clutterest/nn/hyper_network.hpp"
#include "clutterest/nn/implicit_kernel.hpp"
#include "clutterest/nn/implicit_mlp.hpp"

namespace clutterest {

class HyperImplicit {
 public:
  HyperImplicit() = default;
  HyperImplicit(nn::ImplicitArchitecture architecture, nn::Vector parameters)
      : arch_(std::move(architecture)), params_(std::move(parameters)) {
    arch_.validate();
    CLUTTEREST_CHECK(arch_.in(0) == 3,
                     "HyperImplicit: the implicit must take 3D inputs, got " + std::to_string(arch_.in(0)));
    CLUTTEREST_CHECK(params_.size() == arch_.parameter_count(),
                     "HyperImplicit: expected " + std::to_string(arch_.parameter_count()) + " parameters, got " +
                         std::to_string(params_.size()));
    CLUTTEREST_CHECK(params_.allFinite(), "HyperImplicit: parameters contain NaN or infinity");
    if (nn::kernel::supports(arch_))
      packed_ = std::make_shared<const nn::kernel::PackedImplicit>(arch_, params_.data());
  }

  const nn::ImplicitArchitecture& architecture() const { return arch_; }
  const nn::Vector& parameters() const { return params_; }
  /// True when evaluation uses the fused kernel.
  bool fast() const { return packed_ != nullptr; }

  void evaluate(const Cloud& points, Scalars& g) const {
    check_ready();
    g.resize(points.cols());
    if (packed_) {
      nn::kernel::run<nn::kernel::Best>(*packed_, points.data(), points.cols(), g.data(), nullptr);
    } else {
      evaluate_reference(points, g);
    }
  }
  void gradient(const Cloud& points, Scalars& g, Cloud& dg) const {
    check_ready();
    g.resize(points.cols());
    dg.resize(3, points.cols());
    if (packed_) {
      nn::kernel::run<nn::kernel::Best>(*packed_, points.data(), points.cols(), g.data(), dg.data());
    } else {
      gradient_reference(points, g, dg);
    }
  }

  /// The Eigen reference path (any architecture).
  void evaluate_reference(const Cloud& points, Scalars& g) const {
    check_ready();
    nn::ImplicitCache c;
    nn::implicit_forward(arch_, params_.data(), points, c);
    g = c.g.transpose();
  }
  void gradient_reference(const Cloud& points, Scalars& g, Cloud& dg) const;

 private:
  void check_ready() const {
    CLUTTEREST_CHECK(params_.size() > 0, "HyperImplicit: no parameters (default-constructed)");
  }
  nn::ImplicitArchitecture arch_;
  nn::Vector params_;
  std::shared_ptr<const nn::kernel::PackedImplicit> packed_;
};

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE void HyperImplicit::gradient_reference(const Cloud& points, Scalars& g, Cloud& dg) const {
  check_ready();
  nn::ImplicitCache c;
  nn::implicit_forward(arch_, params_.data(), points, c);
  g = c.g.transpose();
  const Eigen::RowVectorXf dlogit = (c.g.array() * (1.0f - c.g.array())).matrix();
  nn::Matrix dX;
  nn::implicit_backward(arch_, params_.data(), c, dlogit, nullptr, &dX);
  dg = dX;
}
#endif

/// The hyper-network as an ImplicitSource: one forward pass per object.
struct HyperSource {
  std::shared_ptr<const nn::HyperNetwork> network;

  HyperSource() = default;
  explicit HyperSource(std::shared_ptr<const nn::HyperNetwork> n) : network(std::move(n)) {}
  explicit HyperSource(nn::HyperNetwork n) : network(std::make_shared<const nn::HyperNetwork>(std::move(n))) {}

  int input_channels() const {
    CLUTTEREST_CHECK(network && !network->empty(), "HyperSource: no network loaded");
    return network->input_channels();
  }
  HyperImplicit implicit_for(const nn::Matrix& input) const {
    CLUTTEREST_CHECK(network && !network->empty(), "HyperSource: no network loaded");
    return HyperImplicit(network->architecture.implicit, network->forward_one(input));
  }
};

}  // namespace clutterest
