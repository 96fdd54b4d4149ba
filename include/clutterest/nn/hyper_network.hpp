#pragma once
// The hyper-network: partial cloud -> the parameters of one implicit MLP per object.
//   PointEncoder (shared per-point MLP + max-pool) -> trunk (dense + ReLU layers) -> linear head
// The head is the concatenation of one linear head per implicit tensor (W_l, s_l, b_l of every
// layer); its output column for object b is that object's flat implicit parameter vector in the
// layout of nn/implicit_mlp.hpp.
//
// Training (the whole chain is differentiable):
//   HyperNetworkCache cache;
//   Matrix params = net.forward(points, offsets, cache);          // P x B
//   for each object b: implicit_forward(arch, params.col(b).data(), queries_b, icache);
//                      implicit_backward(arch, params.col(b).data(), icache, dlogit_b,
//                                        dparams.col(b).data(), nullptr);
//   net.backward(cache, dparams);  // accumulates into net.parameters() tensors
//   adam.step(); net.zero_grad();

#include <Eigen/Core>

#include <string>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/nn/implicit_mlp.hpp"
#include "clutterest/nn/layers.hpp"
#include "clutterest/nn/point_encoder.hpp"

namespace clutterest::nn {

struct HyperNetworkArchitecture {
  PointEncoderArchitecture encoder;
  std::vector<int> trunk{256};  ///< dense + ReLU layers between the pooled feature and the head
  ImplicitArchitecture implicit;

  void validate() const {
    encoder.validate();
    for (int w : trunk) CLUTTEREST_CHECK(w > 0, "hyper-network: trunk widths must be positive");
    implicit.validate();
  }
  int head_inputs() const { return trunk.empty() ? encoder.feature_size() : trunk.back(); }
  bool operator==(const HyperNetworkArchitecture&) const = default;
};

/// Initialisation of the head (see HyperNetwork::init).
struct HyperInitSettings {
  float head_weight_gain = 0.1f;  ///< head W ~ N(0, (gain^2 / in)): the per-object variation
  float bias_std = 0.1f;          ///< std of the implicit biases b_l in the head bias
};

struct HyperNetworkCache {
  PointEncoderCache encoder;
  std::vector<Matrix> trunk;  ///< trunk[0] = pooled feature, trunk[k] = output of trunk layer k
};

class HyperNetwork {
 public:
  HyperNetworkArchitecture architecture;
  PointEncoder encoder;
  std::vector<Dense> trunk;
  Dense head;

  HyperNetwork() = default;
  explicit HyperNetwork(const HyperNetworkArchitecture& a, std::uint64_t seed = 1,
                        const HyperInitSettings& init_settings = {});

  /// Head weights small and random; head bias = a randomly initialised base implicit MLP
  /// (W_l ~ N(0, 2 / in_l), s_l = 1, b_l ~ N(0, bias_std^2)), so that an untrained network emits
  /// a well-conditioned implicit and training learns per-object deviations from it.
  void init_head(std::uint64_t seed, const HyperInitSettings& s) {
    head.init(derive_seed(seed, 0), s.head_weight_gain);
    head.b.value.col(0) = random_implicit_parameters(architecture.implicit, derive_seed(seed, 1), s.bias_std);
  }

  bool empty() const { return encoder.layers.empty(); }
  int input_channels() const { return architecture.encoder.in_channels; }
  Eigen::Index parameter_count() const { return architecture.implicit.parameter_count(); }

  /// The head's input (head_inputs() x B): the encoder and the trunk.
  Matrix features(const Matrix& X, const std::vector<Eigen::Index>& offsets, HyperNetworkCache& c,
                  bool fused_layers = false) const;
  /// Implicit parameters (P x B) for the B objects whose points are the columns of X.
  Matrix forward(const Matrix& X, const std::vector<Eigen::Index>& offsets, HyperNetworkCache& c) const;
  /// Single object: implicit parameters of the object whose points are the columns of X.
  Vector forward_one(const Matrix& X) const {
    HyperNetworkCache c;
    return forward(X, {0, X.cols()}, c).col(0);
  }

  /// Backward from dL/dparams (P x B); accumulates every parameter gradient; dL/dX if dX.
  void backward(const HyperNetworkCache& c, const Matrix& dparams, Matrix* dX = nullptr);
  /// Backward from dL/dfeatures (head_inputs() x B) through the trunk and the encoder (the head
  /// untouched: a trainer may run it once for many feature batches).
  void backward_features(const HyperNetworkCache& c, Matrix d, Matrix* dX = nullptr);

  void zero_grad() {
    encoder.zero_grad();
    for (auto& t : trunk) t.zero_grad();
    head.zero_grad();
  }

  /// Every trainable tensor, named "encoder.<k>.W|b", "trunk.<k>.W|b", "head.W|b".
  std::vector<NamedTensor> parameters() {
    std::vector<NamedTensor> out;
    encoder.collect(out, "encoder");
    for (std::size_t k = 0; k < trunk.size(); ++k) trunk[k].collect(out, "trunk." + std::to_string(k));
    head.collect(out, "head");
    return out;
  }
  std::vector<std::pair<std::string, const Tensor*>> parameters() const {
    std::vector<std::pair<std::string, const Tensor*>> out;
    for (const auto& p : const_cast<HyperNetwork*>(this)->parameters()) out.emplace_back(p.name, p.tensor);
    return out;
  }
};

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE void HyperNetwork::backward_features(const HyperNetworkCache& c, Matrix d, Matrix* dX) {
  CLUTTEREST_CHECK(
      c.trunk.size() == trunk.size() + 1 && d.rows() == c.trunk.back().rows() && d.cols() == c.trunk.back().cols(),
      "hyper-network backward: feature gradient does not match the forward pass");
  Matrix dprev;
  for (std::size_t k = trunk.size(); k-- > 0;) {
    relu_backward_inplace(d, c.trunk[k + 1]);
    trunk[k].backward(c.trunk[k], d, &dprev);
    d.swap(dprev);
  }
  encoder.backward(c.encoder, d, dX);
}
#endif

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE void HyperNetwork::backward(const HyperNetworkCache& c, const Matrix& dparams, Matrix* dX) {
  CLUTTEREST_CHECK(
      c.trunk.size() == trunk.size() + 1 && dparams.rows() == head.out() && dparams.cols() == c.trunk.back().cols(),
      "hyper-network backward: gradient does not match the forward pass");
  Matrix d;
  head.backward(c.trunk.back(), dparams, &d);
  backward_features(c, d, dX);
}
#endif

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE Matrix HyperNetwork::forward(const Matrix& X, const std::vector<Eigen::Index>& offsets,
                                               HyperNetworkCache& c) const {
  features(X, offsets, c);
  return head.forward(c.trunk.back());
}
#endif

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE Matrix HyperNetwork::features(const Matrix& X, const std::vector<Eigen::Index>& offsets,
                                                HyperNetworkCache& c, bool fused_layers) const {
  CLUTTEREST_CHECK(!empty(), "hyper-network: no network loaded");
  c.trunk.resize(trunk.size() + 1);
  c.trunk[0] = encoder.forward(X, offsets, c.encoder, fused_layers);
  for (std::size_t k = 0; k < trunk.size(); ++k) {
    trunk[k].forward(c.trunk[k], c.trunk[k + 1]);
    relu_inplace(c.trunk[k + 1]);
  }
  return c.trunk.back();
}
#endif

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE HyperNetwork::HyperNetwork(const HyperNetworkArchitecture& a, std::uint64_t seed,
                                             const HyperInitSettings& init_settings)
    : architecture(a) {
  a.validate();
  encoder = PointEncoder(a.encoder, derive_seed(seed, 0));
  int in = a.encoder.feature_size();
  for (std::size_t k = 0; k < a.trunk.size(); ++k) {
    trunk.emplace_back(in, a.trunk[k]);
    trunk.back().init(derive_seed(seed, 100 + k));
    in = a.trunk[k];
  }
  head = Dense(in, static_cast<int>(a.implicit.parameter_count()));
  init_head(derive_seed(seed, 1000), init_settings);
}
#endif

}  // namespace clutterest::nn
