#pragma once
// Shared by ScaleEstimator and ShapeEstimator: partial cloud (world) -> object frame ->
// normalised units (nn/normalization.hpp), and the per-point network input built from it; the
// prism-guided estimators' input (the prism of the partial cloud with its visible-top channel),
// which the trainer builds its examples from too.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <utility>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/geometry/object_frame.hpp"
#include "clutterest/geometry/prism.hpp"
#include "clutterest/implicit/implicit.hpp"
#include "clutterest/nn/layers.hpp"
#include "clutterest/nn/normalization.hpp"

namespace clutterest {

/// The implicit type an ImplicitSource makes.
template <class Source>
using source_implicit_t =
    std::remove_cvref_t<decltype(std::declval<const Source&>().implicit_for(std::declval<const nn::Matrix&>()))>;

struct NormalizedObject {
  Cloud object_points;  ///< partial cloud in the object frame (metres)
  nn::Normalization normalization;
  Cloud normalized;  ///< normalization.normalize(object_points)
};

/// World-frame partial cloud -> object frame -> normalised units. The table (world z = 0) is at
/// z = -frame.centroid.z() in the object frame.
/// Coordinates beyond this distance from the origin (metres) are rejected as bad input.
inline constexpr float kMaxCoordinate = 100.0f;
/// Larger partial clouds are thinned to at most this many points by an even stride (every k-th
/// point, deterministic): memory stays bounded for any input, and the max-pooled encoder is
/// insensitive to the density change.
inline constexpr Eigen::Index kMaxEstimatorPoints = 16384;

CLUTTEREST_INLINE NormalizedObject normalize_object(const Cloud& partial_world, const ObjectFrame& frame,
                                                    const nn::NormalizationSettings& s)
#if CLUTTEREST_DEFINE
{
  check_cloud(partial_world, "estimate: partial cloud");
  const float reach = partial_world.cwiseAbs().maxCoeff();
  CLUTTEREST_CHECK(reach <= kMaxCoordinate,
                   "estimate: partial cloud has a coordinate of magnitude " + std::to_string(reach) +
                       " m, beyond the " + std::to_string(kMaxCoordinate) + " m limit (clouds are world-frame metres)");
  CLUTTEREST_CHECK(frame.centroid.allFinite() && std::isfinite(frame.yaw), "estimate: object frame is not finite");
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
#else
    ;
#endif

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

/// The network input of the prism-guided estimators, in some frame.
struct PrismInputSettings {
  CloudPrismSettings prism;   ///< prism construction from the partial cloud
  int top_points = 192;       ///< points drawn from the visible top
  int inferred_points = 192;  ///< points drawn from the walls and the bottom
  nn::NormalizationSettings normalization;
};

/// Prism points of a partial cloud in the normalised frame, with their visible flags.
struct NormalizedPrism {
  NormalizedObject object;            ///< the partial in the object frame / normalised (network_input.hpp)
  Cloud points;                       ///< prism points, normalised units
  std::vector<std::uint8_t> visible;  ///< 1 = visible top, 0 = wall or bottom
};

inline NormalizedPrism normalized_prism(const Cloud& partial_world, const ObjectFrame& frame,
                                        const PrismInputSettings& s) {
  NormalizedPrism out;
  out.object = normalize_object(partial_world, frame, s.normalization);
  const PrismSurface prism = extruded_prism(partial_world, s.prism);
  out.points = out.object.normalization.normalize(transform(frame.to_object(), prism.points));
  out.visible.resize(prism.parts.size());
  for (std::size_t i = 0; i < prism.parts.size(); ++i) out.visible[i] = prism.parts[i] == PrismPart::top;
  return out;
}

/// A fixed-size draw of prism points: `top` from the visible ones and `inferred` from the
/// others (with replacement when there are fewer; all from the other group when one is empty).
/// Returns indices into the prism.
inline std::vector<Eigen::Index> draw_prism_points(const std::vector<std::uint8_t>& visible, int top, int inferred,
                                                   std::uint64_t seed) {
  std::vector<Eigen::Index> vis, inf;
  for (std::size_t i = 0; i < visible.size(); ++i) (visible[i] ? vis : inf).push_back(static_cast<Eigen::Index>(i));
  CLUTTEREST_CHECK(!vis.empty() || !inf.empty(), "draw_prism_points: empty prism");
  if (vis.empty()) vis.swap(inf);  // no visible points: draw everything from the others
  if (inf.empty()) {
    top += inferred;
    inferred = 0;
  }
  Rng rng(seed);
  std::vector<Eigen::Index> out;
  out.reserve(static_cast<std::size_t>(top + inferred));
  auto draw = [&](const std::vector<Eigen::Index>& from, int n) {
    if (static_cast<int>(from.size()) <= n) {  // all of them, then random repeats
      out.insert(out.end(), from.begin(), from.end());
      for (int k = static_cast<int>(from.size()); k < n; ++k) out.push_back(from[rng.below(from.size())]);
      return;
    }
    // Partial Fisher-Yates: n distinct.
    std::vector<Eigen::Index> pool = from;
    for (int k = 0; k < n; ++k) {
      const std::size_t j = static_cast<std::size_t>(k) + rng.below(pool.size() - static_cast<std::size_t>(k));
      std::swap(pool[static_cast<std::size_t>(k)], pool[j]);
      out.push_back(pool[static_cast<std::size_t>(k)]);
    }
  };
  draw(vis, top);
  if (inferred > 0) draw(inf, inferred);
  return out;
}

/// 4 x n network input: xyz (already in the network's frame) and the visible flag.
inline nn::Matrix prism_network_input(const Cloud& points, const std::vector<std::uint8_t>& visible,
                                      const std::vector<Eigen::Index>& pick) {
  nn::Matrix in(4, static_cast<Eigen::Index>(pick.size()));
  for (std::size_t k = 0; k < pick.size(); ++k) {
    in.col(static_cast<Eigen::Index>(k)).head<3>() = points.col(pick[k]);
    in(3, static_cast<Eigen::Index>(k)) = visible[static_cast<std::size_t>(pick[k])] ? 1.0f : 0.0f;
  }
  return in;
}

}  // namespace clutterest
