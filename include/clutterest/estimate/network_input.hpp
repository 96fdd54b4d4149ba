#pragma once
// Shared by ScaleEstimator and ShapeEstimator: partial cloud (world) -> object frame ->
// normalised units (nn/normalization.hpp), and the per-point network input built from it.

#include <cmath>
#include <type_traits>
#include <utility>

#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/geometry/object_frame.hpp"
#include "clutterest/implicit/implicit.hpp"
#include "clutterest/nn/layers.hpp"
#include "clutterest/nn/normalization.hpp"

namespace clutterest {

/// The implicit type an ImplicitSource makes.
template <class Source>
using source_implicit_t =
    std::remove_cvref_t<decltype(std::declval<const Source&>().implicit_for(std::declval<const nn::Matrix&>()))>;

struct NormalizedObject {
  Cloud object_points;         ///< partial cloud in the object frame (metres)
  nn::Normalization normalization;
  Cloud normalized;            ///< normalization.normalize(object_points)
};

/// World-frame partial cloud -> object frame -> normalised units. The table (world z = 0) is at
/// z = -frame.centroid.z() in the object frame.
/// Coordinates beyond this distance from the origin (metres) are rejected as bad input.
inline constexpr float kMaxCoordinate = 100.0f;
/// Larger partial clouds are thinned to at most this many points by an even stride (every k-th
/// point, deterministic): memory stays bounded for any input, and the max-pooled encoder is
/// insensitive to the density change.
inline constexpr Eigen::Index kMaxEstimatorPoints = 16384;

inline NormalizedObject normalize_object(const Cloud& partial_world, const ObjectFrame& frame,
                                         const nn::NormalizationSettings& s) {
  check_cloud(partial_world, "estimate: partial cloud");
  const float reach = partial_world.cwiseAbs().maxCoeff();
  CLUTTEREST_CHECK(reach <= kMaxCoordinate,
                   "estimate: partial cloud has a coordinate of magnitude " + std::to_string(reach) +
                       " m, beyond the " + std::to_string(kMaxCoordinate) +
                       " m limit (clouds are world-frame metres)");
  CLUTTEREST_CHECK(frame.centroid.allFinite() && std::isfinite(frame.yaw),
                   "estimate: object frame is not finite");
  NormalizedObject o;
  if (partial_world.cols() > kMaxEstimatorPoints) {
    const Eigen::Index stride = (partial_world.cols() + kMaxEstimatorPoints - 1) / kMaxEstimatorPoints;
    Cloud thinned(3, (partial_world.cols() + stride - 1) / stride);
    for (Eigen::Index i = 0; i < thinned.cols(); ++i) thinned.col(i) = partial_world.col(i * stride);
    o.object_points = transform(frame.to_object(), thinned);
  } else {
    o.object_points = transform(frame.to_object(), partial_world);
  }
  o.normalization = nn::compute_normalization(o.object_points, -frame.centroid.z(), s);
  o.normalized = o.normalization.normalize(o.object_points);
  return o;
}

/// Network input (channels x N) from normalised points: channels = 3 gives xyz; channels = 4
/// appends a constant 1 per point (the "observed point" flag the trainer may use).
inline nn::Matrix network_input(const Cloud& points, int channels) {
  CLUTTEREST_CHECK(channels == 3 || channels == 4,
                   "estimate: the network takes " + std::to_string(channels) +
                       " input channels; estimators build 3 (xyz) or 4 (xyz + observed flag)");
  nn::Matrix in(channels, points.cols());
  in.topRows(3) = points;
  if (channels == 4) in.row(3).setOnes();
  return in;
}

}  // namespace clutterest
