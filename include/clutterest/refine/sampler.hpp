#pragma once
// Proposal samplers: the initial proposals of the refinement (the paper: p_i ~ Gaussian).

#include <concepts>
#include <cstdint>

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/core/types.hpp"

namespace clutterest {

/// s.sample(n, seed, out) fills out (3 x n) with n proposals; the same seed gives the same ones.
template <class S>
concept ProposalSampler = requires(const S s, Eigen::Index n, std::uint64_t seed, Cloud& out) {
  s.sample(n, seed, out);
};

/// Independent per-axis Gaussian proposals, N(mean_k, sigma_k^2). Draw order: proposal by
/// proposal, x then y then z, from Rng(seed).normal().
struct GaussianSampler {
  struct Settings {
    Vec3 mean = Vec3::Zero();
    Vec3 sigma = Vec3::Constant(0.3f);
  };
  Settings settings;

  void sample(Eigen::Index n, std::uint64_t seed, Cloud& out) const {
    CLUTTEREST_CHECK(n > 0, "GaussianSampler: proposal count must be positive, got " + std::to_string(n));
    CLUTTEREST_CHECK(settings.mean.allFinite() && (settings.sigma.array() >= 0.0f).all() && settings.sigma.allFinite(),
                     "GaussianSampler: mean must be finite and sigma finite and >= 0");
    Rng rng(seed);
    out.resize(3, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) out(k, i) = static_cast<float>(rng.normal(settings.mean[k], settings.sigma[k]));
  }
  Cloud sample(Eigen::Index n, std::uint64_t seed) const {
    Cloud out;
    sample(n, seed, out);
    return out;
  }
};

}  // namespace clutterest
