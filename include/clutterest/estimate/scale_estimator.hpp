#pragma once
// ScaleEstimator (the paper's Eq. (2)-(6)): partial cloud -> anisotropic scale factors with U_scale.
//
// Scale factors alpha = (ax, ay, az) are in normalised units (nn/normalization.hpp): alpha_k is
// the object's full extent along object-frame axis k divided by Normalization::scale. Training
// labels a proposal alpha positive when IoU(alpha-scaled shape, true shape) >= 0.75 (Eq. 2).
// Inference: the scale hyper-network maps the normalised partial cloud to an implicit g(alpha);
// N proposals are refined on L = |1 - g| (Eq. 3-5); the estimate is the refined proposal of
// highest confidence (Eq. 6) and U_scale = 1 - that confidence (Eq. 4).

#include <algorithm>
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
class ScaleEstimator {
 public:
  using Implicit = source_implicit_t<Source>;
  using Refiner = ProposalRefiner<Implicit, Optimizer, Sampler>;

  struct Settings {
    nn::NormalizationSettings normalization;
  };

  Source source;
  Settings settings;
  Refiner refiner = default_refiner();

  ScaleEstimator() = default;
  explicit ScaleEstimator(Source s) : source(std::move(s)) {}

  /// Defaults for scale factors: 2048 proposals ~ N(0.7, 0.3^2) per axis, clamped to
  /// [0.05, 1.6]^3, 20 Adam iterations (lr 0.1), keep the final proposals.
  static Refiner default_refiner() {
    Refiner r;
    r.settings.proposals = 2048;
    r.settings.box_min = Vec3::Constant(0.05f);
    r.settings.box_max = Vec3::Constant(1.6f);
    r.sampler.settings.mean = Vec3::Constant(0.7f);
    r.sampler.settings.sigma = Vec3::Constant(0.3f);
    return r;
  }

  ScaleEstimate estimate(const Cloud& partial_world, const ObjectFrame& frame, std::uint64_t seed) const {
    const NormalizedObject o = normalize_object(partial_world, frame, settings.normalization);
    const Implicit f = source.implicit_for(network_input(o.normalized, source.input_channels()));
    const RefineResult r = refiner.refine(f, seed);
    Eigen::Index best = 0;  // Eq. (6)
    for (Eigen::Index i = 1; i < r.confidence.size(); ++i)
      if (r.confidence[i] > r.confidence[best]) best = i;
    ScaleEstimate e;
    e.factors = r.proposals.col(best);
    e.uncertainty = std::clamp(1.0f - r.confidence[best], 0.0f, 1.0f);  // Eq. (4)
    return e;
  }
};

/// Metric full extents (metres, object frame) of the scale estimate of this partial cloud.
inline Vec3 metric_extents(const ScaleEstimate& scale, const Cloud& partial_world, const ObjectFrame& frame,
                           const nn::NormalizationSettings& s = {}) {
  return scale.factors * normalize_object(partial_world, frame, s).normalization.scale;
}

}  // namespace clutterest
