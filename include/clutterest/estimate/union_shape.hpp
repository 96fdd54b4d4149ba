#pragma once
// UnionShapeEstimator<A, B>: one completion from two shape estimators on the same scale, A's
// points followed by B's. The learned `union` estimator of the programs pairs the prism-guided
// refinement (accurate where the prism is right: the seen top and the walls under it) with the
// paper's refinement from Gaussian proposals (which reaches surface the prism misses: rounded
// bottoms, overhangs), docs/training.md; the paper's part is capped at the prism-guided part's
// proposal count (PaperRefinement::max_points), since a larger share dilutes the accurate part.
// Each point keeps its own estimator's U_shape (the second's raised to second_min_uncertainty).

#include <cstdint>
#include <utility>

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/estimate/estimate.hpp"

namespace clutterest {

template <ShapeEstimatorLike A, ShapeEstimatorLike B>
class UnionShapeEstimator {
 public:
  A first;
  B second;
  /// A fallback of `second` (its prism, marked uncertain) adds nothing that `first` lacks: drop it.
  /// The union is marked `fallback` when `first`'s part is its fallback.
  bool drop_second_fallback = true;
  /// The second part's U_shape is at least this (0 = its own). The `union` estimator sets 0.5: the
  /// paper's acceptance gives its points U < 0.2 even where the camera saw nothing, and a map that
  /// confident there draws the guided push away from what the union guessed.
  float second_min_uncertainty = 0.0f;

  UnionShapeEstimator() = default;
  UnionShapeEstimator(A a, B b) : first(std::move(a)), second(std::move(b)) {}

  ShapeEstimate estimate(const Cloud& partial_world, const ObjectFrame& frame, const ScaleEstimate& scale,
                         std::uint64_t seed) const {
    ShapeEstimate a = first.estimate(partial_world, frame, scale, derive_seed(seed, 1));
    ShapeEstimate b = second.estimate(partial_world, frame, scale, derive_seed(seed, 2));
    CLUTTEREST_CHECK(a.uncertainty.size() == a.points.cols() && b.uncertainty.size() == b.points.cols(),
                     "UnionShapeEstimator: an estimator returned points and uncertainties of different sizes");
    a.accepted += b.accepted;
    a.proposal_iterations += b.proposal_iterations;
    if (b.fallback && drop_second_fallback) return a;
    const Eigen::Index m = a.points.cols();
    a.points.conservativeResize(3, m + b.points.cols());
    a.points.rightCols(b.points.cols()) = b.points;
    a.uncertainty.conservativeResize(m + b.uncertainty.size());
    a.uncertainty.tail(b.uncertainty.size()) = b.uncertainty.cwiseMax(second_min_uncertainty);
    return a;
  }
};

}  // namespace clutterest
