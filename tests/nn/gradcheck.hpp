#pragma once
// Finite-difference gradient checks shared by the nn/ and implicit/ tests.

#include <Eigen/Core>

#include <cmath>
#include <functional>

#include "clutterest/core/random.hpp"

namespace gradcheck {

/// Central differences of `loss` with respect to the n floats at `x`, compared with the
/// analytic gradient `g`: returns ||fd - g|| / max(||fd||, ||g||, tiny). Checks at most
/// `max_entries` entries (spread evenly) to keep tests fast. Entries whose difference quotients
/// at h and h/2 disagree (a ReLU kink or a max-pool switch inside the step) are skipped; when
/// more than a tenth are skipped the check fails (returns 1).
inline double relative_error(const std::function<double()>& loss, float* x, const float* g, Eigen::Index n,
                             float h = 1e-3f, Eigen::Index max_entries = 200) {
  const Eigen::Index stride = std::max<Eigen::Index>(1, n / max_entries);
  auto quotient = [&](Eigen::Index i, float step) {
    const float x0 = x[i];
    x[i] = x0 + step;
    const double lp = loss();
    x[i] = x0 - step;
    const double lm = loss();
    x[i] = x0;
    return (lp - lm) / (2.0 * static_cast<double>(step));
  };
  double diff2 = 0.0, fd2 = 0.0, g2 = 0.0;
  Eigen::Index checked = 0, skipped = 0;
  for (Eigen::Index i = 0; i < n; i += stride) {
    const double fd = quotient(i, h);
    const double fd_half = quotient(i, 0.5f * h);
    ++checked;
    if (std::abs(fd - fd_half) > 0.05 * std::max(std::abs(fd), std::abs(fd_half)) + 1e-3) {
      ++skipped;
      continue;
    }
    diff2 += (fd - g[i]) * (fd - g[i]);
    fd2 += fd * fd;
    g2 += static_cast<double>(g[i]) * g[i];
  }
  if (skipped * 10 > checked) return 1.0;
  return std::sqrt(diff2) / std::max({std::sqrt(fd2), std::sqrt(g2), 1e-12});
}

inline Eigen::MatrixXf random_matrix(Eigen::Index r, Eigen::Index c, std::uint64_t seed, double std = 1.0) {
  clutterest::Rng rng(seed);
  Eigen::MatrixXf m(r, c);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.normal(0.0, std));
  return m;
}

/// sum(R .* Y) in double.
inline double dot(const Eigen::MatrixXf& R, const Eigen::MatrixXf& Y) {
  return (R.cast<double>().array() * Y.cast<double>().array()).sum();
}

}  // namespace gradcheck
