#pragma once
// Scripted estimators for tests and for running the loop without a trained model:
//  - PassthroughScale: scale factors 1 with a fixed U_scale;
//  - PassthroughShape: the partial cloud itself (fixed U_shape), optionally plus its points
//    mirrored through the object's vertical centre axis (a crude guess at the hidden half, with
//    a higher U_shape).
// They satisfy ScaleEstimatorLike / ShapeEstimatorLike and ignore the seed (deterministic).

#include <cstdint>
#include <string>

#include "clutterest/core/error.hpp"
#include "clutterest/estimate/estimate.hpp"

namespace clutterest {

struct PassthroughScale {
  struct Settings {
    float uncertainty = 0.3f;  ///< U_scale reported for every object
  };
  Settings settings;

  ScaleEstimate estimate(const Cloud& partial, const ObjectFrame& /*frame*/, std::uint64_t /*seed*/) const {
    check_cloud(partial, "PassthroughScale: partial cloud");
    CLUTTEREST_CHECK(settings.uncertainty >= 0.0f && settings.uncertainty <= 1.0f,
                     "PassthroughScale: uncertainty must be in [0, 1]");
    ScaleEstimate s;
    s.factors = Vec3::Ones();
    s.uncertainty = settings.uncertainty;
    return s;
  }
};

struct PassthroughShape {
  struct Settings {
    float observed_uncertainty = 0.1f;  ///< U_shape of the observed points
    bool mirror = true;                 ///< add the points mirrored through the centroid (x-y)
    float mirrored_uncertainty = 0.6f;  ///< U_shape of the mirrored points
  };
  Settings settings;

  ShapeEstimate estimate(const Cloud& partial, const ObjectFrame& frame, const ScaleEstimate& /*scale*/,
                         std::uint64_t /*seed*/) const {
    check_cloud(partial, "PassthroughShape: partial cloud");
    CLUTTEREST_CHECK(settings.observed_uncertainty >= 0.0f && settings.observed_uncertainty <= 1.0f &&
                         settings.mirrored_uncertainty >= 0.0f && settings.mirrored_uncertainty <= 1.0f,
                     "PassthroughShape: uncertainties must be in [0, 1]");
    const Eigen::Index n = partial.cols();
    const Eigen::Index m = settings.mirror ? 2 * n : n;
    ShapeEstimate s;
    s.points.resize(3, m);
    s.uncertainty.resize(m);
    s.points.leftCols(n) = partial;
    s.uncertainty.head(n).setConstant(settings.observed_uncertainty);
    if (settings.mirror) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const Vec3 p = partial.col(i);
        s.points.col(n + i) = Vec3(2.0f * frame.centroid.x() - p.x(), 2.0f * frame.centroid.y() - p.y(), p.z());
      }
      s.uncertainty.tail(n).setConstant(settings.mirrored_uncertainty);
    }
    return s;
  }
};

}  // namespace clutterest
