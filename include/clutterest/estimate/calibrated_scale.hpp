#pragma once
// CalibratedScaleEstimator<E>: any scale estimator whose U_scale is replaced by a measured one.
// U_scale = 1 - g(alpha) (Eq. 4) is the probability that the scale estimate misses Eq. (2)'s label
// (IoU of the scaled boxes >= 0.75) only where the scale field is calibrated. Measured on
// development bin scenes (docs/uncertainty.md, "A measured U_scale"), it ranks objects well and
// is far too small: 41 % of objects with U_scale between 0.01 and 0.03 miss the label. A
// ScaleCalibration is that measurement as a table: per bin of the raw U_scale, the rate of
// estimates that miss the label.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/estimate/estimate.hpp"

namespace clutterest {

/// A measured U_scale by bins of the raw U_scale: value[i] for u in [u_edges[i], u_edges[i + 1]),
/// the last bin open above. Empty: the raw U_scale is kept.
struct ScaleCalibration {
  std::vector<float> u_edges;  ///< lower edges, ascending, from 0
  std::vector<float> value;    ///< one per bin, in [0, 1]

  bool empty() const { return u_edges.empty() && value.empty(); }

  void validate() const {
    if (empty()) return;
    CLUTTEREST_CHECK(u_edges.front() == 0.0f, "ScaleCalibration: u_edges must start at 0");
    for (std::size_t i = 1; i < u_edges.size(); ++i)
      CLUTTEREST_CHECK(std::isfinite(u_edges[i]) && u_edges[i] > u_edges[i - 1],
                       "ScaleCalibration: u_edges must ascend");
    CLUTTEREST_CHECK(value.size() == u_edges.size(), "ScaleCalibration: " + std::to_string(value.size()) +
                                                         " values for " + std::to_string(u_edges.size()) + " bins");
    for (float v : value) CLUTTEREST_CHECK(v >= 0.0f && v <= 1.0f, "ScaleCalibration: values must be in [0, 1]");
  }

  /// The measured U_scale of a raw U_scale u (u itself when the table is empty).
  float operator()(float u) const {
    if (empty()) return u;
    const auto it = std::upper_bound(u_edges.begin() + 1, u_edges.end(), u);
    return value[static_cast<std::size_t>(it - u_edges.begin()) - 1];
  }
};

template <ScaleEstimatorLike E>
class CalibratedScaleEstimator {
 public:
  E inner;
  ScaleCalibration calibration;

  CalibratedScaleEstimator(E e, ScaleCalibration c) : inner(std::move(e)), calibration(std::move(c)) {
    calibration.validate();
  }

  ScaleEstimate estimate(const Cloud& partial_world, const ObjectFrame& frame, std::uint64_t seed) const {
    calibration.validate();  // a public member: it may have changed since construction
    ScaleEstimate s = inner.estimate(partial_world, frame, seed);
    CLUTTEREST_CHECK(std::isfinite(s.uncertainty) && s.uncertainty >= 0.0f && s.uncertainty <= 1.0f,
                     "CalibratedScaleEstimator: the estimator returned U_scale " + std::to_string(s.uncertainty) +
                         ", outside [0, 1]");
    s.uncertainty = calibration(s.uncertainty);
    return s;
  }
};

}  // namespace clutterest
