#pragma once
// PrismImplicit: the classical, analytic surface field of a top-down partial view. It is built
// from the extruded prism (geometry/prism.hpp: visible top, walls dropped from the outline to
// the table, footprint bottom) and satisfies ImplicitFunction, so it plugs into the proposal
// refiner and the estimators exactly like the learned field.
//
//   g(p) = max over the k nearest prism points q_j of  c_j * exp(-|p - q_j|^2 / (2 sigma^2))
//
// where the peak confidence c_j says how sure the view is about q_j: 1 on the visible top,
// decreasing down the walls the camera did not see (wall_rim at the rim -> wall_table at the
// table) and bottom_confidence on the footprint. Uncertainty 1 - g is therefore lowest on what
// was seen and grows with the distance to the prism surface.

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/geometry/kdtree.hpp"
#include "clutterest/geometry/prism.hpp"
#include "clutterest/implicit/implicit.hpp"

namespace clutterest {

struct PrismImplicitSettings {
  float sigma = 0.02f;                  ///< width of the confidence ridge, in the field's units
  int neighbors = 4;                    ///< k nearest prism points considered per query
  float top_confidence = 1.0f;          ///< peak confidence on the visible top
  float wall_rim_confidence = 0.95f;    ///< on the walls just below the visible rim
  float wall_table_confidence = 0.85f;  ///< on the walls at the table
  float bottom_confidence = 0.85f;      ///< on the footprint (never seen from above)

  void validate() const {
    CLUTTEREST_CHECK(sigma > 0.0f && std::isfinite(sigma), "PrismImplicit: sigma must be positive");
    CLUTTEREST_CHECK(neighbors >= 1, "PrismImplicit: neighbors must be >= 1");
    for (float c : {top_confidence, wall_rim_confidence, wall_table_confidence, bottom_confidence})
      CLUTTEREST_CHECK(c > 0.0f && c <= 1.0f, "PrismImplicit: peak confidences must be in (0, 1]");
  }
};

/// Peak confidence of every prism point (see the file comment).
inline Scalars prism_peak_confidence(const PrismSurface& prism, const PrismImplicitSettings& s) {
  Scalars c(prism.size());
  for (Eigen::Index i = 0; i < prism.size(); ++i) {
    switch (prism.parts[static_cast<std::size_t>(i)]) {
      case PrismPart::top:
        c[i] = s.top_confidence;
        break;
      case PrismPart::wall: {
        const float f = std::clamp(prism.depth_fraction[i], 0.0f, 1.0f);
        c[i] = (1.0f - f) * s.wall_rim_confidence + f * s.wall_table_confidence;
        break;
      }
      case PrismPart::bottom:
        c[i] = s.bottom_confidence;
        break;
    }
  }
  return c;
}

class PrismImplicit {
 public:
  PrismImplicitSettings settings;

  PrismImplicit() = default;

  /// Field over `points` (3 x M, any frame; queries must be in the same frame) with the peak
  /// confidence `peak[j]` of every point.
  PrismImplicit(const Cloud& points, const Scalars& peak, const PrismImplicitSettings& s = {}) : settings(s) {
    s.validate();
    check_cloud(points, "PrismImplicit: prism points");
    CLUTTEREST_CHECK(peak.size() == points.cols(), "PrismImplicit: need one peak confidence per prism point");
    // (a loop: Eigen's vectorised min/max reductions trip GCC 12's maybe-uninitialized warning)
    for (Eigen::Index i = 0; i < peak.size(); ++i)
      CLUTTEREST_CHECK(std::isfinite(peak[i]) && peak[i] >= 0.0f && peak[i] <= 1.0f,
                       "PrismImplicit: peak confidences must be in [0, 1]");
    tree_ = std::make_shared<const KdTree>(points);
    peak_ = std::make_shared<const Scalars>(peak);
  }

  /// Field of a prism surface (its frame) with the settings' peak confidences.
  explicit PrismImplicit(const PrismSurface& prism, const PrismImplicitSettings& s = {})
      : PrismImplicit(prism.points, prism_peak_confidence(prism, s), s) {}

  bool empty() const { return !tree_; }
  const Cloud& points() const {
    CLUTTEREST_CHECK(tree_, "PrismImplicit: empty field");
    return tree_->points();
  }
  const Scalars& peak_confidence() const {
    CLUTTEREST_CHECK(peak_, "PrismImplicit: empty field");
    return *peak_;
  }

  void evaluate(const Cloud& points, Scalars& g) const {
    CLUTTEREST_CHECK(tree_, "PrismImplicit: evaluate on an empty field");
    g.resize(points.cols());
    Vec3 unused;
    for (Eigen::Index i = 0; i < points.cols(); ++i) g[i] = value(points.col(i), nullptr, unused);
  }

  void gradient(const Cloud& points, Scalars& g, Cloud& dg) const {
    CLUTTEREST_CHECK(tree_, "PrismImplicit: gradient on an empty field");
    g.resize(points.cols());
    dg.resize(3, points.cols());
    Vec3 d;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      g[i] = value(points.col(i), &d, d);
      dg.col(i) = d;
    }
  }

 private:
  // g at p; with grad, also dg/dp of the winning term: -g (p - q) / sigma^2.
  float value(const Vec3& p, Vec3* grad, Vec3& grad_out) const {
    if (!p.allFinite()) {
      if (grad) grad_out.setZero();
      return 0.0f;
    }
    const float inv2s2 = 0.5f / (settings.sigma * settings.sigma);
    float best = 0.0f;
    Eigen::Index arg = -1;
    for (const Neighbor& n : tree_->knn(p, settings.neighbors)) {
      const float v = (*peak_)[n.index] * std::exp(-n.squared_distance * inv2s2);
      if (v > best) {
        best = v;
        arg = n.index;
      }
    }
    if (grad) {
      grad_out = arg >= 0 ? Vec3(-2.0f * inv2s2 * best * (p - tree_->points().col(arg))) : Vec3(Vec3::Zero());
    }
    return best;
  }

  std::shared_ptr<const KdTree> tree_;
  std::shared_ptr<const Scalars> peak_;
};

static_assert(ImplicitFunction<PrismImplicit>);

}  // namespace clutterest
