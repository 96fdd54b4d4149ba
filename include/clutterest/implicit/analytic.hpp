#pragma once
// Analytic implicits for exact tests: the confidence is a function of the signed distance d to
// a primitive, g = 1 / (1 + (d / sigma)^2), which is 1 exactly on the surface and has non-zero
// gradient everywhere off the surface. Uncertainty 1 - g < u  <=>  |d| < sigma sqrt(u / (1 - u)).

#include <cmath>

#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/implicit/implicit.hpp"

namespace clutterest {

/// Signed distance to a sphere and its gradient.
struct SphereSdf {
  Vec3 center = Vec3::Zero();
  float radius = 0.25f;
  float distance(const Vec3& p, Vec3& grad) const {
    const Vec3 r = p - center;
    const float n = r.norm();
    grad = n > 0.0f ? Vec3(r / n) : Vec3::UnitX();
    return n - radius;
  }
};

/// Signed distance to an axis-aligned box (centre, half extents) and its (sub)gradient.
struct BoxSdf {
  Vec3 center = Vec3::Zero();
  Vec3 half_extents = Vec3::Constant(0.25f);
  float distance(const Vec3& p, Vec3& grad) const {
    const Vec3 r = p - center;
    const Vec3 sgn = r.unaryExpr([](float x) { return x < 0.0f ? -1.0f : 1.0f; });
    const Vec3 q = r.cwiseAbs() - half_extents;
    const Vec3 o = q.cwiseMax(0.0f);
    const float on = o.norm();
    if (on > 0.0f) {  // outside
      grad = (o / on).cwiseProduct(sgn);
      return on;
    }
    Eigen::Index k = 0;  // inside: nearest face
    const float d = q.maxCoeff(&k);
    grad = Vec3::Zero();
    grad[k] = sgn[k];
    return d;
  }
};

/// Signed distance to a z-aligned cylinder (centre, radius, half height) and its gradient.
struct CylinderSdf {
  Vec3 center = Vec3::Zero();
  float radius = 0.2f;
  float half_height = 0.25f;
  float distance(const Vec3& p, Vec3& grad) const {
    const Vec3 r = p - center;
    const float rho = r.head<2>().norm();
    const Vec2 radial = rho > 0.0f ? Vec2(r.head<2>() / rho) : Vec2::UnitX();
    const float sz = r.z() < 0.0f ? -1.0f : 1.0f;
    const float q0 = rho - radius, q1 = std::abs(r.z()) - half_height;
    const float o0 = std::max(q0, 0.0f), o1 = std::max(q1, 0.0f);
    const float on = std::sqrt(o0 * o0 + o1 * o1);
    if (on > 0.0f) {
      grad << radial * (o0 / on), sz * (o1 / on);
      return on;
    }
    if (q0 > q1) {
      grad << radial, 0.0f;
      return q0;
    }
    grad << 0.0f, 0.0f, sz;
    return q1;
  }
};

/// ImplicitFunction from a signed-distance primitive: g = 1 / (1 + (d / sigma)^2).
template <class Sdf>
struct AnalyticImplicit {
  Sdf sdf;
  float sigma = 0.01f;  ///< distance at which g = 0.5

  void evaluate(const Cloud& points, Scalars& g) const {
    CLUTTEREST_CHECK(sigma > 0.0f, "analytic implicit: sigma must be positive");
    g.resize(points.cols());
    Vec3 grad;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      const float t = sdf.distance(points.col(i), grad) / sigma;
      g[i] = 1.0f / (1.0f + t * t);
    }
  }
  void gradient(const Cloud& points, Scalars& g, Cloud& dg) const {
    CLUTTEREST_CHECK(sigma > 0.0f, "analytic implicit: sigma must be positive");
    g.resize(points.cols());
    dg.resize(3, points.cols());
    Vec3 grad;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      const float t = sdf.distance(points.col(i), grad) / sigma;
      const float gi = 1.0f / (1.0f + t * t);
      g[i] = gi;
      dg.col(i) = (-2.0f * t / sigma * gi * gi) * grad;  // dg/dd * grad d
    }
  }
};

using SphereImplicit = AnalyticImplicit<SphereSdf>;
using BoxImplicit = AnalyticImplicit<BoxSdf>;
using CylinderImplicit = AnalyticImplicit<CylinderSdf>;

}  // namespace clutterest
