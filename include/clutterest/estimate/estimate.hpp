#pragma once
// Result types of scale and shape estimation, shared by estimators, fusion, strategies and
// the explorer.

#include <concepts>
#include <cstdint>
#include <string>

#include "clutterest/core/error.hpp"

#include "clutterest/core/types.hpp"
#include "clutterest/geometry/object_frame.hpp"

namespace clutterest {

/// Eq. (6): the refined scale proposal of highest confidence; Eq. (4): U_scale = 1 - confidence.
struct ScaleEstimate {
  Vec3 factors = Vec3::Ones();  ///< anisotropic scale factors (ax, ay, az), object frame
  float uncertainty = 1.0f;     ///< U_scale in [0, 1]
};

/// The completed shape, world frame, with per-point shape uncertainty U_shape = 1 - g(p).
struct ShapeEstimate {
  Cloud points;         ///< 3 x M, world frame, metres
  Scalars uncertainty;  ///< M values in [0, 1]
  /// The estimator accepted too few refined proposals and returned its fallback instead (the
  /// prism-guided estimators: the prism of the view, marked uncertain).
  bool fallback = false;
  /// Refined proposals that passed the estimator's acceptance (before any fallback or cap);
  /// with every iterate collected, one proposal can count once per iteration.
  Eigen::Index accepted = 0;
  /// Gradient evaluations of the proposal refinement (proposals x iterations, fewer with
  /// convergence skipping); 0 for estimators that do not refine.
  Eigen::Index proposal_iterations = 0;
};

/// Everything known about one object after one observation.
struct ObjectEstimate {
  int instance = 0;   ///< instance id in the observation's mask
  Cloud partial;      ///< observed partial cloud, world frame
  ObjectFrame frame;  ///< object frame of the partial cloud
  ScaleEstimate scale;
  ShapeEstimate shape;
  Scalars fused;  ///< per-point fused uncertainty (Eq. 7), same size as shape.points
  /// Where the object may continue out of sight without being part of the estimate (the hidden
  /// extent under its occluders, explore/explorer.hpp): the maps project these points with the
  /// shape, scoring does not see them. Empty when the extent joined the shape or there is none.
  Cloud hidden;
  Scalars hidden_fused;  ///< their fused uncertainty, same size as hidden
};

/// Throws unless the per-point arrays of `e` match its clouds (`who` starts the message).
inline void check_estimate_sizes(const ObjectEstimate& e, const std::string& who) {
  CLUTTEREST_CHECK(e.fused.size() == e.shape.points.cols(), who + " has " + std::to_string(e.shape.points.cols()) +
                                                                " points but " + std::to_string(e.fused.size()) +
                                                                " fused uncertainties");
  CLUTTEREST_CHECK(e.hidden_fused.size() == e.hidden.cols(),
                   who + " has " + std::to_string(e.hidden.cols()) + " hidden points but " +
                       std::to_string(e.hidden_fused.size()) + " fused uncertainties for them");
}

/// A scale estimator: partial cloud (world frame) and its object frame -> scale factors with
/// U_scale (Eq. 3-6). `seed` drives the proposal sampling.
template <class E>
concept ScaleEstimatorLike = requires(const E e, const Cloud& partial, const ObjectFrame& frame, std::uint64_t seed) {
  { e.estimate(partial, frame, seed) } -> std::convertible_to<ScaleEstimate>;
};

/// A shape estimator: partial cloud (world frame), its object frame and the estimated scale ->
/// completed shape in the world frame with per-point U_shape.
template <class E>
concept ShapeEstimatorLike = requires(const E e, const Cloud& partial, const ObjectFrame& frame,
                                      const ScaleEstimate& scale, std::uint64_t seed) {
  { e.estimate(partial, frame, scale, seed) } -> std::convertible_to<ShapeEstimate>;
};

}  // namespace clutterest
