#pragma once
// The per-object tail of the explorers' completion (InteractiveExplorer::finish): the free-space
// rule on a completed shape, the hidden extent as a prism, joining two estimates.

#include <cmath>
#include <utility>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/estimate/estimate.hpp"
#include "clutterest/sensing/free_space.hpp"
#include "clutterest/sensing/hidden_extent.hpp"
#include "clutterest/sensing/observation.hpp"

namespace clutterest {

/// The free-space rule (sensing/free_space.hpp): removes the completed points that the
/// observation shows to be empty (the camera saw a surface beyond them), with their U_shape.
/// Returns the number removed. An estimate that would lose every point is left as it is.
inline Eigen::Index remove_free_space_points(ShapeEstimate& shape, const Observation& obs,
                                             const FreeSpaceSettings& settings) {
  CLUTTEREST_CHECK(shape.uncertainty.size() == shape.points.cols(),
                   "remove_free_space_points: need one uncertainty per point");
  if (shape.points.cols() == 0) return 0;
  const std::vector<Eigen::Index> keep = outside_free_space(shape.points, obs.depth, obs.camera, settings);
  const Eigen::Index removed = shape.points.cols() - static_cast<Eigen::Index>(keep.size());
  if (removed == 0 || keep.empty()) return 0;
  Cloud p(3, static_cast<Eigen::Index>(keep.size()));
  Scalars u(static_cast<Eigen::Index>(keep.size()));
  for (std::size_t j = 0; j < keep.size(); ++j) {
    p.col(static_cast<Eigen::Index>(j)) = shape.points.col(keep[j]);
    u[static_cast<Eigen::Index>(j)] = shape.uncertainty[keep[j]];
  }
  shape.points = std::move(p);
  shape.uncertainty = std::move(u);
  return removed;
}

/// The hidden extent of one object as a prism (sensing/hidden_extent.hpp): its top continued
/// under the occluders and a copy of it at `bottom` (the shape's lowest height), every point with
/// U_shape = `uncertainty`. These points lie in hidden space by construction: where the camera
/// cannot tell whether the object goes on.
inline ShapeEstimate hidden_prism(const HiddenExtent& he, float bottom, float uncertainty) {
  CLUTTEREST_CHECK(uncertainty >= 0.0f && uncertainty <= 1.0f, "hidden_prism: uncertainty must be in [0, 1]");
  CLUTTEREST_CHECK(std::isfinite(bottom), "hidden_prism: bottom must be finite");
  const Eigen::Index n = he.top.cols();
  ShapeEstimate h;
  h.points.resize(3, 2 * n);
  h.points.leftCols(n) = he.top;
  h.points.rightCols(n) = he.top;
  h.points.rightCols(n).row(2).setConstant(bottom);
  h.uncertainty = Scalars::Constant(2 * n, uncertainty);
  return h;
}

/// `a` followed by `b` (points and their uncertainties).
CLUTTEREST_INLINE ShapeEstimate concat_shapes(const ShapeEstimate& a, const ShapeEstimate& b)
#if CLUTTEREST_DEFINE
{
  ShapeEstimate c;
  c.points.resize(3, a.points.cols() + b.points.cols());
  c.points << a.points, b.points;
  c.uncertainty.resize(a.uncertainty.size() + b.uncertainty.size());
  c.uncertainty << a.uncertainty, b.uncertainty;
  c.fallback = a.fallback || b.fallback;
  c.accepted = a.accepted + b.accepted;
  c.proposal_iterations = a.proposal_iterations + b.proposal_iterations;
  return c;
}
#else
    ;
#endif

}  // namespace clutterest
