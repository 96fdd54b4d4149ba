#pragma once
// ProposalRefiner (seed Eq. (3)-(5)): draw N proposals, refine them by minimising
// L = |1 - g(p)| with an optimiser policy for a fixed number of iterations, keep the proposals
// whose uncertainty 1 - g is below a threshold. Used for shape points (ShapeEstimator) and for
// scale factors (ScaleEstimator) alike.
//
// Proposals are clamped to a box after every step (docs/training.md: outside the volume the
// network was trained on the field is untrained and proposals drift into spurious maxima).
// All buffers are allocated before the iteration loop; the loop itself allocates nothing.

#include <cmath>
#include <cstdint>
#include <utility>

#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/implicit/implicit.hpp"
#include "clutterest/refine/optimizers.hpp"
#include "clutterest/refine/sampler.hpp"

namespace clutterest {

/// Which refined proposals are candidates for acceptance.
enum class Keep {
  final,            ///< the proposals after the last iteration (the paper)
  every_iteration,  ///< every iterate, including the initial and the final one (HyperPCR)
};

struct RefinerSettings {
  Eigen::Index proposals = 16384;
  int iterations = 20;
  float max_uncertainty = 0.2f;  ///< accept when 1 - g < max_uncertainty
  Keep keep = Keep::final;
  bool clamp = true;             ///< clamp proposals to [box_min, box_max] (initial and each step)
  Vec3 box_min = Vec3::Constant(-0.6f);
  Vec3 box_max = Vec3::Constant(0.6f);
};

struct RefineResult {
  Cloud points;         ///< accepted proposals (3 x M)
  Scalars uncertainty;  ///< their uncertainty 1 - g (M)
  Cloud proposals;      ///< all proposals after the last iteration (3 x N)
  Scalars confidence;   ///< g at those proposals (N)
};

template <ImplicitFunction Implicit, ProposalOptimizer Optimizer = AdamOptimizer,
          ProposalSampler Sampler = GaussianSampler>
struct ProposalRefiner {
  using Settings = RefinerSettings;
  Settings settings;
  Optimizer optimizer;
  Sampler sampler;

  /// Refines settings.proposals proposals drawn by the sampler with `seed`.
  RefineResult refine(const Implicit& f, std::uint64_t seed) const {
    check_settings();
    Cloud x;
    sampler.sample(settings.proposals, seed, x);
    CLUTTEREST_CHECK(x.cols() == settings.proposals, "ProposalRefiner: sampler returned " +
                                                         std::to_string(x.cols()) + " proposals");
    return refine_from(f, std::move(x));
  }

  /// Refines the given initial proposals (settings.proposals is ignored).
  RefineResult refine_from(const Implicit& f, Cloud x) const {
    check_settings();
    check_cloud(x, "ProposalRefiner: initial proposals");
    const Eigen::Index n = x.cols();
    if (settings.clamp) clamp(x);

    // Every buffer the loop touches, allocated once.
    typename Optimizer::State state = optimizer.init(x);
    Scalars g(n);
    Cloud dg(3, n), grad(3, n);
    const Eigen::Index capacity = settings.keep == Keep::every_iteration
                                      ? n * static_cast<Eigen::Index>(settings.iterations + 1)
                                      : n;
    RefineResult r;
    r.points.resize(3, capacity);
    r.uncertainty.resize(capacity);
    Eigen::Index kept = 0;
    auto collect = [&] {
      for (Eigen::Index i = 0; i < n; ++i) {
        const float u = 1.0f - g[i];
        if (u < settings.max_uncertainty) {
          r.points.col(kept) = x.col(i);
          r.uncertainty[kept] = u;
          ++kept;
        }
      }
    };

    for (int it = 0; it < settings.iterations; ++it) {
      f.gradient(x, g, dg);
      if (settings.keep == Keep::every_iteration) collect();
      // Eq. (5): dL/dp = -sign(1 - g) dg/dp for L = |1 - g|.
      for (Eigen::Index i = 0; i < n; ++i) {
        const float d = 1.0f - g[i];
        const float s = d > 0.0f ? -1.0f : (d < 0.0f ? 1.0f : 0.0f);
        grad.col(i) = s * dg.col(i);
      }
      optimizer.step(state, x, grad);
      if (settings.clamp) clamp(x);
    }
    f.evaluate(x, g);
    collect();

    r.points.conservativeResize(3, kept);
    r.uncertainty.conservativeResize(kept);
    r.proposals = std::move(x);
    r.confidence = std::move(g);
    return r;
  }

 private:
  void check_settings() const {
    CLUTTEREST_CHECK(settings.proposals > 0, "ProposalRefiner: proposals must be positive");
    CLUTTEREST_CHECK(settings.iterations >= 0, "ProposalRefiner: iterations must be >= 0");
    CLUTTEREST_CHECK(settings.max_uncertainty > 0.0f && settings.max_uncertainty <= 1.0f,
                     "ProposalRefiner: max_uncertainty must be in (0, 1]");
    CLUTTEREST_CHECK(!settings.clamp || (settings.box_min.array() < settings.box_max.array()).all(),
                     "ProposalRefiner: clamp box must have box_min < box_max on every axis");
  }
  void clamp(Cloud& x) const {
    for (Eigen::Index i = 0; i < x.cols(); ++i)
      x.col(i) = x.col(i).cwiseMax(settings.box_min).cwiseMin(settings.box_max);
  }
};

}  // namespace clutterest
