#pragma once
// ShapeEstimator: partial cloud + scale estimate -> completed shape (world frame) with per-point
// U_shape = 1 - g (docs/method.md step 3).
//   1. partial (world) -> object frame -> normalised units (nn/normalization.hpp)
//   2. un-scale: q = p_normalised / alpha (per axis), so the object spans about a unit cube
//   3. the shape hyper-network maps the un-scaled partial to the implicit g(q); N proposals are
//      refined with Adam (lr 0.1, 20 iterations) on |1 - g|; accepted when 1 - g < 0.2
//   4. re-scale (q * alpha), de-normalise, back to the world frame.

#include <cstdint>
#include <utility>

#include "clutterest/core/error.hpp"
#include "clutterest/estimate/estimate.hpp"
#include "clutterest/estimate/network_input.hpp"
#include "clutterest/implicit/hyper_implicit.hpp"
#include "clutterest/implicit/implicit.hpp"
#include "clutterest/refine/optimizers.hpp"
#include "clutterest/refine/proposal_refiner.hpp"
#include "clutterest/refine/sampler.hpp"

namespace clutterest {

template <ImplicitSource Source = HyperSource, ProposalOptimizer Optimizer = AdamOptimizer,
          ProposalSampler Sampler = GaussianSampler>
class ShapeEstimator {
 public:
  using Implicit = source_implicit_t<Source>;
  using Refiner = ProposalRefiner<Implicit, Optimizer, Sampler>;

  struct Settings {
    nn::NormalizationSettings normalization;
    /// When no proposal is accepted: return the partial points with uncertainty 1 instead of an
    /// empty shape.
    bool fallback_to_partial = true;
  };

  Source source;
  Settings settings;
  /// Defaults: 16384 proposals ~ N(0, 0.3^2), clamped to [-0.6, 0.6]^3 (un-scaled units),
  /// 20 Adam iterations with lr 0.1, accept 1 - g < 0.2, keep the final proposals (the paper).
  Refiner refiner;

  ShapeEstimator() = default;
  explicit ShapeEstimator(Source s) : source(std::move(s)) {}

  ShapeEstimate estimate(const Cloud& partial_world, const ObjectFrame& frame, const ScaleEstimate& scale,
                         std::uint64_t seed) const {
    CLUTTEREST_CHECK(scale.factors.allFinite() && (scale.factors.array() > 0.0f).all(),
                     "ShapeEstimator: scale factors must be positive and finite");
    const NormalizedObject o = normalize_object(partial_world, frame, settings.normalization);
    const Vec3 inv = scale.factors.cwiseInverse();
    const Cloud unscaled = inv.asDiagonal() * o.normalized;
    const Implicit f = source.implicit_for(network_input(unscaled, source.input_channels()));
    const RefineResult r = refiner.refine(f, seed);
    ShapeEstimate e;
    if (r.points.cols() == 0 && settings.fallback_to_partial) {
      e.points = partial_world;
      e.uncertainty = Scalars::Ones(partial_world.cols());
      return e;
    }
    const Cloud rescaled = scale.factors.asDiagonal() * r.points;
    e.points = transform(frame.to_world(), o.normalization.denormalize(rescaled));
    e.uncertainty = r.uncertainty;
    return e;
  }
};

}  // namespace clutterest
