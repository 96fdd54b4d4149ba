#pragma once
// ProposalRefiner (the paper's Eq. (3)-(5)): draw N proposals, refine them by minimising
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
#include <vector>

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
  bool clamp = true;  ///< clamp proposals to [box_min, box_max] (initial and each step)
  Vec3 box_min = Vec3::Constant(-0.6f);
  Vec3 box_max = Vec3::Constant(0.6f);
  /// Convergence skipping (0 = off): a proposal whose step was shorter than this for
  /// `converged_patience` iterations in a row is frozen, and later iterations evaluate the
  /// implicit on the proposals still moving only. Needs Keep::final and a CompactableOptimizer.
  float converged_step = 0.0f;
  int converged_patience = 2;
};

struct RefineResult {
  Cloud points;                          ///< accepted proposals (3 x M)
  Scalars uncertainty;                   ///< their uncertainty 1 - g (M)
  Cloud proposals;                       ///< all proposals after the last iteration (3 x N)
  Scalars confidence;                    ///< g at those proposals (N)
  Eigen::Index proposal_iterations = 0;  ///< gradient evaluations (N x iterations without skipping)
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
    CLUTTEREST_CHECK(x.cols() == settings.proposals,
                     "ProposalRefiner: sampler returned " + std::to_string(x.cols()) + " proposals");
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
    const Eigen::Index capacity =
        settings.keep == Keep::every_iteration ? n * static_cast<Eigen::Index>(settings.iterations + 1) : n;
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

    if (skipping()) {
      refine_skipping(f, x, state, g, dg, grad, r);
    } else {
      r.proposal_iterations = n * settings.iterations;
      for (int it = 0; it < settings.iterations; ++it) {
        f.gradient(x, g, dg);
        if (settings.keep == Keep::every_iteration) collect();
        loss_gradient(g, dg, grad);
        optimizer.step(state, x, grad);
        if (settings.clamp) clamp(x);
      }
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
  // Eq. (5): dL/dp = -sign(1 - g) dg/dp for L = |1 - g|, over the first g.size() proposals.
  static void loss_gradient(const Scalars& g, const Cloud& dg, Cloud& grad) {
    for (Eigen::Index i = 0; i < g.size(); ++i) {
      const float d = 1.0f - g[i];
      const float s = d > 0.0f ? -1.0f : (d < 0.0f ? 1.0f : 0.0f);
      grad.col(i) = s * dg.col(i);
    }
  }

  bool skipping() const {
    return settings.converged_step > 0.0f && settings.keep == Keep::final && CompactableOptimizer<Optimizer>;
  }

  // The iterations with convergence skipping: the moving proposals are kept compact in xa (their
  // indices in `index`), frozen ones are written back to x. Allocates when it compacts.
  void refine_skipping(const Implicit& f, Cloud& x, typename Optimizer::State& state, Scalars& g, Cloud& dg,
                       Cloud& grad, RefineResult& r) const {
    if constexpr (CompactableOptimizer<Optimizer>) {
      std::vector<Eigen::Index> index(static_cast<std::size_t>(x.cols()));
      for (std::size_t i = 0; i < index.size(); ++i) index[i] = static_cast<Eigen::Index>(i);
      std::vector<int> still(index.size(), 0);  // iterations in a row with a short step
      Cloud xa = x, before(3, x.cols());
      std::vector<Eigen::Index> keep;
      keep.reserve(index.size());
      const float tol2 = settings.converged_step * settings.converged_step;
      for (int it = 0; it < settings.iterations && xa.cols() > 0; ++it) {
        const Eigen::Index na = xa.cols();
        r.proposal_iterations += na;
        f.gradient(xa, g, dg);
        loss_gradient(g, dg, grad);
        before.leftCols(na) = xa;
        optimizer.step(state, xa, grad);
        if (settings.clamp) clamp(xa);
        keep.clear();
        for (Eigen::Index i = 0; i < na; ++i) {
          int& c = still[static_cast<std::size_t>(i)];
          c = (xa.col(i) - before.col(i)).squaredNorm() < tol2 ? c + 1 : 0;
          if (c >= settings.converged_patience)
            x.col(index[static_cast<std::size_t>(i)]) = xa.col(i);
          else
            keep.push_back(i);
        }
        if (static_cast<Eigen::Index>(keep.size()) == na) continue;
        optimizer.compact(state, keep);
        std::vector<Eigen::Index> next(keep.size());
        std::vector<int> next_still(keep.size());
        for (std::size_t j = 0; j < keep.size(); ++j) {
          next[j] = index[static_cast<std::size_t>(keep[j])];
          next_still[j] = still[static_cast<std::size_t>(keep[j])];
        }
        xa = detail::gather_columns(xa, keep);
        index.swap(next);
        still.swap(next_still);
        g.resize(xa.cols());
        dg.resize(3, xa.cols());
        grad.resize(3, xa.cols());
      }
      for (std::size_t j = 0; j < index.size(); ++j) x.col(index[j]) = xa.col(static_cast<Eigen::Index>(j));
      g.resize(x.cols());
      dg.resize(3, x.cols());
    }
  }

  void check_settings() const {
    CLUTTEREST_CHECK(settings.proposals > 0, "ProposalRefiner: proposals must be positive");
    CLUTTEREST_CHECK(settings.iterations >= 0, "ProposalRefiner: iterations must be >= 0");
    CLUTTEREST_CHECK(settings.max_uncertainty > 0.0f && settings.max_uncertainty <= 1.0f,
                     "ProposalRefiner: max_uncertainty must be in (0, 1]");
    CLUTTEREST_CHECK(!settings.clamp || (settings.box_min.array() < settings.box_max.array()).all(),
                     "ProposalRefiner: clamp box must have box_min < box_max on every axis");
    CLUTTEREST_CHECK(
        std::isfinite(settings.converged_step) && settings.converged_step >= 0.0f && settings.converged_patience >= 1,
        "ProposalRefiner: converged_step must be >= 0 (0 = off), converged_patience >= 1");
  }
  void clamp(Cloud& x) const {
    for (Eigen::Index i = 0; i < x.cols(); ++i)
      x.col(i) = x.col(i).cwiseMax(settings.box_min).cwiseMin(settings.box_max);
  }
};

}  // namespace clutterest
