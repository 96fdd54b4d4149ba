#pragma once
// Uncertainty fusion (the paper's Sec. III-C): per-point fused uncertainty from the per-point shape
// uncertainty U_shape_ij and the per-object scale uncertainty U_scale_j.
//
// A fusion policy is a small type with `fuse(shape, scale) -> Scalars` (one value per shape
// point, in [0, 1]). RadialExpFusion is the paper's Eq. (7); LinearFusion, MaxFusion and
// EitherFusion are alternatives without the radial term.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <string>
#include <string_view>
#include <vector>

#include "clutterest/core/choice.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/estimate/estimate.hpp"

namespace clutterest {

template <class F>
concept UncertaintyFusion = requires(const F f, const ShapeEstimate& shape, const ScaleEstimate& scale) {
  { f.fuse(shape, scale) } -> std::convertible_to<Scalars>;
};

namespace detail {
inline void check_fusion_input(const ShapeEstimate& shape, const ScaleEstimate& scale, const char* who) {
  CLUTTEREST_CHECK(shape.uncertainty.size() == shape.points.cols(),
                   std::string(who) + ": shape has " + std::to_string(shape.points.cols()) + " points but " +
                       std::to_string(shape.uncertainty.size()) + " uncertainties");
  CLUTTEREST_CHECK(shape.points.allFinite() && shape.uncertainty.allFinite(),
                   std::string(who) + ": shape contains NaN or infinite values");
  CLUTTEREST_CHECK(std::isfinite(scale.uncertainty), std::string(who) + ": scale uncertainty is not finite");
}
}  // namespace detail

/// Centre and radius used by Eq. (7): the object's centre is the mean of its completed points in
/// the x-y plane, r the radius of the circumscribed circle about it (the largest x-y distance
/// of a completed point), d_i the x-y distance of point i to the centre. Top-down, because the
/// fused values are projected onto the top-down map.
struct RadialGeometry {
  Vec2 centre = Vec2::Zero();
  float radius = 0.0f;
};

inline RadialGeometry radial_geometry(const Cloud& points) {
  RadialGeometry g;
  if (points.cols() == 0) return g;
  g.centre = points.topRows<2>().cast<double>().rowwise().mean().cast<float>();
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    g.radius = std::max(g.radius, (points.col(i).head<2>() - g.centre).norm());
  }
  return g;
}

/// Eq. (7): U_ij = lambda * U_shape_ij + (1 - lambda) * U_scale_j * exp(-(r - d) / r).
/// Points on the rim (d = r) carry the whole scale uncertainty, the centre exp(-1) of it: a
/// wrong scale moves the rim most. Output is clamped to [0, 1].
struct RadialExpFusion {
  static constexpr std::string_view name = "radial-exp";  ///< its name in a Choice (core/choice.hpp)
  static constexpr std::string_view label = "Eq. (7)";
  struct Settings {
    float lambda = 0.8f;  ///< weight of the shape term (the paper: 0.8)
  };
  Settings settings;
  /// The same with a smaller shape weight, so that a measured U_scale counts for more
  /// (docs/uncertainty.md, "Eq. (7)'s weight"); not the paper's.
  static std::vector<Preset<RadialExpFusion>> presets() {
    return {{"radial-exp-0.6", "Eq. (7) with lambda 0.6 instead of the paper's 0.8",
             [](RadialExpFusion& f) { f.settings.lambda = 0.6f; }},
            {"radial-exp-0.4", "Eq. (7) with lambda 0.4 instead of the paper's 0.8",
             [](RadialExpFusion& f) { f.settings.lambda = 0.4f; }}};
  }

  Scalars fuse(const ShapeEstimate& shape, const ScaleEstimate& scale) const {
    detail::check_fusion_input(shape, scale, "RadialExpFusion");
    const float lambda = settings.lambda;
    CLUTTEREST_CHECK(lambda >= 0.0f && lambda <= 1.0f,
                     "RadialExpFusion: lambda must be in [0, 1], got " + std::to_string(lambda));
    const RadialGeometry g = radial_geometry(shape.points);
    Scalars out(shape.points.cols());
    for (Eigen::Index i = 0; i < shape.points.cols(); ++i) {
      const float d = (shape.points.col(i).head<2>() - g.centre).norm();
      // A single point (r = 0) is its own rim.
      const float radial = g.radius > 0.0f ? std::exp(-(g.radius - d) / g.radius) : 1.0f;
      const float u = lambda * shape.uncertainty[i] + (1.0f - lambda) * scale.uncertainty * radial;
      out[i] = std::clamp(u, 0.0f, 1.0f);
    }
    return out;
  }
};

/// U_ij = lambda * U_shape_ij + (1 - lambda) * U_scale_j (Eq. (7) without the radial term).
struct LinearFusion {
  static constexpr std::string_view name = "linear";  ///< its name in a Choice (core/choice.hpp)
  struct Settings {
    float lambda = 0.8f;
  };
  Settings settings;

  Scalars fuse(const ShapeEstimate& shape, const ScaleEstimate& scale) const {
    detail::check_fusion_input(shape, scale, "LinearFusion");
    const float lambda = settings.lambda;
    CLUTTEREST_CHECK(lambda >= 0.0f && lambda <= 1.0f,
                     "LinearFusion: lambda must be in [0, 1], got " + std::to_string(lambda));
    // Plain loops: GCC 12 with AVX-512 reports a false maybe-uninitialized on Eigen's
    // scalar cwiseMax/cwiseMin.
    Scalars out(shape.uncertainty.size());
    for (Eigen::Index i = 0; i < out.size(); ++i) {
      out[i] = std::clamp(lambda * shape.uncertainty[i] + (1.0f - lambda) * scale.uncertainty, 0.0f, 1.0f);
    }
    return out;
  }
};

/// U_ij = max(U_shape_ij, U_scale_j): pessimistic, no weight to tune.
struct MaxFusion {
  static constexpr std::string_view name = "max";  ///< its name in a Choice (core/choice.hpp)
  struct Settings {};
  Settings settings;

  Scalars fuse(const ShapeEstimate& shape, const ScaleEstimate& scale) const {
    detail::check_fusion_input(shape, scale, "MaxFusion");
    Scalars out(shape.uncertainty.size());
    for (Eigen::Index i = 0; i < out.size(); ++i) {
      out[i] = std::clamp(std::max(shape.uncertainty[i], scale.uncertainty), 0.0f, 1.0f);
    }
    return out;
  }
};

/// U_ij = 1 - (1 - U_shape_ij) (1 - U_scale_j): a point is right only when its shape and its
/// object's scale both are, the two read as independent probabilities of error. Meant for measured
/// uncertainties (CalibratedShapeEstimator, CalibratedScaleEstimator), where each is such a rate.
struct EitherFusion {
  static constexpr std::string_view name = "either";  ///< its name in a Choice (core/choice.hpp)
  struct Settings {};
  Settings settings;

  Scalars fuse(const ShapeEstimate& shape, const ScaleEstimate& scale) const {
    detail::check_fusion_input(shape, scale, "EitherFusion");
    const float right_scale = 1.0f - std::clamp(scale.uncertainty, 0.0f, 1.0f);
    Scalars out(shape.uncertainty.size());
    for (Eigen::Index i = 0; i < out.size(); ++i)
      out[i] = 1.0f - (1.0f - std::clamp(shape.uncertainty[i], 0.0f, 1.0f)) * right_scale;
    return out;
  }
};

/// A run-time choice of fusion policy (core/choice.hpp), e.g. a program's --fusion flag.
template <UncertaintyFusion... Ts>
struct FusionChoice : Choice<Ts...> {
  using Choice<Ts...>::Choice;
  Scalars fuse(const ShapeEstimate& shape, const ScaleEstimate& scale) const {
    return this->visit([&](const auto& f) -> Scalars { return f.fuse(shape, scale); });
  }
};

}  // namespace clutterest
