#pragma once
// CalibratedShapeEstimator<E>: any shape estimator whose U_shape is replaced by a measured one.
// U_shape = 1 - g means "how likely the point is off the surface" only when the field's g is
// calibrated where the point lies. Measured on development bin scenes (docs/uncertainty.md,
// "A measured U_shape"), the learned field is calibrated near what the camera saw and
// overconfident far from it: among the paper's accepted points (1 - g < 0.2) more than 3 cm from
// every observed point, about 60 % lie farther than the 2 mm label shell from the true surface.
// A PointCalibration is that measurement as a table: per bin of the point's own U_shape and its
// distance to the nearest observed point of the object, the rate of points off the shell.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/estimate/estimate.hpp"
#include "clutterest/geometry/kdtree.hpp"

namespace clutterest {

/// A measured U_shape by bins of the raw U_shape and of the distance (metres) to the nearest
/// observed point: value[i * d_bins() + j] for u in [u_edges[i], u_edges[i + 1]) and d in
/// [d_edges[j], d_edges[j + 1]); the last bin of each axis is open above (as many bins as edges).
struct PointCalibration {
  std::vector<float> u_edges;  ///< lower edges, ascending, from 0
  std::vector<float> d_edges;  ///< lower edges, ascending, from 0 (metres)
  std::vector<float> value;    ///< u_bins() x d_bins(), row-major, in [0, 1]

  int u_bins() const { return static_cast<int>(u_edges.size()); }
  int d_bins() const { return static_cast<int>(d_edges.size()); }

  void validate() const {
    auto ascending_from_zero = [](const std::vector<float>& e) {
      if (e.empty() || e.front() != 0.0f) return false;
      for (std::size_t i = 1; i < e.size(); ++i)
        if (!(e[i] > e[i - 1]) || !std::isfinite(e[i])) return false;
      return true;
    };
    CLUTTEREST_CHECK(ascending_from_zero(u_edges), "PointCalibration: u_edges must ascend from 0");
    CLUTTEREST_CHECK(ascending_from_zero(d_edges), "PointCalibration: d_edges must ascend from 0");
    CLUTTEREST_CHECK(value.size() == static_cast<std::size_t>(u_bins()) * static_cast<std::size_t>(d_bins()),
                     "PointCalibration: " + std::to_string(value.size()) + " values for " + std::to_string(u_bins()) +
                         " x " + std::to_string(d_bins()) + " bins");
    for (float v : value) CLUTTEREST_CHECK(v >= 0.0f && v <= 1.0f, "PointCalibration: values must be in [0, 1]");
  }

  /// The measured U_shape of a point of raw U_shape u at distance d from the observed points.
  float operator()(float u, float d) const {
    return value[static_cast<std::size_t>(bin(u_edges, u) * d_bins() + bin(d_edges, d))];
  }

 private:
  static int bin(const std::vector<float>& edges, float x) {
    return static_cast<int>(std::upper_bound(edges.begin() + 1, edges.end(), x) - edges.begin()) - 1;
  }
};

template <ShapeEstimatorLike E>
class CalibratedShapeEstimator {
 public:
  E inner;
  PointCalibration calibration;

  CalibratedShapeEstimator(E e, PointCalibration c) : inner(std::move(e)), calibration(std::move(c)) {
    calibration.validate();
  }

  ShapeEstimate estimate(const Cloud& partial_world, const ObjectFrame& frame, const ScaleEstimate& scale,
                         std::uint64_t seed) const {
    calibration.validate();  // a public member: it may have changed since construction
    ShapeEstimate s = inner.estimate(partial_world, frame, scale, seed);
    CLUTTEREST_CHECK(s.uncertainty.size() == s.points.cols(),
                     "CalibratedShapeEstimator: the estimator returned points and uncertainties of different sizes");
    CLUTTEREST_CHECK(s.uncertainty.allFinite(),
                     "CalibratedShapeEstimator: the estimator returned a non-finite U_shape");
    if (s.points.cols() == 0 || partial_world.cols() == 0) return s;
    const std::vector<Neighbor> near = KdTree(partial_world).nearest_neighbors(s.points);
    for (Eigen::Index i = 0; i < s.points.cols(); ++i)
      s.uncertainty[i] = calibration(s.uncertainty[i], near[static_cast<std::size_t>(i)].distance());
    return s;
  }
};

}  // namespace clutterest
