#pragma once
// Training labels (docs/method.md step 3).
//  - Shape: query points in the normalised object frame, label 1 when the point lies within
//    `surface_threshold` of the true surface, else 0: 0.005 in the queries' own units (the
//    normalised reading), or, with `label_scale`, in the units the axes are scaled to (the trainer's
//    metres reading: label_scale = alpha x normalisation scale, threshold in metres). Queries are
//    uniform in the normalised volume, near the true surface (surface + Gaussian offset), on the
//    true surface, and (optionally) near given guide points (the prism the estimator starts from).
//  - Scale: proposals of anisotropic scale factors, label 1 when
//    IoU(alpha * Y_hat, Y) >= 0.75 (Eq. 2).

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "clutterest/core/random.hpp"
#include "clutterest/geometry/mesh_distance.hpp"
#include "clutterest/geometry/sampling.hpp"

namespace clutterest {

/// Queries with their binary labels (one query per column).
struct LabeledQueries {
  Cloud points;    ///< 3 x Q
  Scalars labels;  ///< Q values in {0, 1}
};

struct ShapeQuerySettings {
  int uniform = 512;                 ///< uniform in the box [volume_min, volume_max]
  int near_surface = 512;            ///< true surface sample + N(0, near_sigma^2) per axis
  int on_surface = 256;              ///< exactly on the true surface (label 1)
  int near_guide = 256;              ///< guide point + N(0, guide_sigma^2) per axis (if guides given)
  float surface_threshold = 0.005f;  ///< label 1 within this distance (units: see label_scale)
  /// Per-axis factors applied to queries and mesh before the distance is measured (1 = the
  /// queries' own units).
  Vec3 label_scale = Vec3::Ones();
  float near_sigma = 0.02f;
  float guide_sigma = 0.03f;
  Vec3 volume_min = Vec3::Constant(-1.0f);
  Vec3 volume_max = Vec3::Constant(1.0f);

  int total(bool with_guides) const { return uniform + near_surface + on_surface + (with_guides ? near_guide : 0); }
  void validate() const {
    CLUTTEREST_CHECK(uniform >= 0 && near_surface >= 0 && on_surface >= 0 && near_guide >= 0,
                     "shape queries: counts must be >= 0");
    CLUTTEREST_CHECK(surface_threshold > 0.0f, "shape queries: surface_threshold must be positive");
    CLUTTEREST_CHECK(near_sigma >= 0.0f && guide_sigma >= 0.0f, "shape queries: sigmas must be >= 0");
    CLUTTEREST_CHECK((volume_max.array() > volume_min.array()).all(),
                     "shape queries: volume_max must exceed volume_min on every axis");
    CLUTTEREST_CHECK(label_scale.allFinite() && (label_scale.array() > 0.0f).all(),
                     "shape queries: label_scale must be positive and finite");
  }
};

/// Label of one point against a mesh distance grid built with radius > threshold.
inline float surface_label(const MeshDistanceGrid& grid, const Vec3& p, float threshold) {
  return grid.distance(p) <= threshold ? 1.0f : 0.0f;
}

/// Shape queries and labels for the true surface `mesh` (already in the normalised frame).
/// `guides` (3 x G, may be empty) are the points near which extra queries are drawn; queries
/// outside the volume are clamped into it. Deterministic for a seed.
inline LabeledQueries shape_queries(const TriangleMesh& mesh, const Cloud& guides, const ShapeQuerySettings& s,
                                    std::uint64_t seed) {
  s.validate();
  check_mesh(mesh, "shape_queries: mesh");
  const bool with_guides = guides.cols() > 0 && s.near_guide > 0;
  if (with_guides) check_cloud(guides, "shape_queries: guides");
  const int q = s.total(with_guides);
  LabeledQueries out;
  out.points.resize(3, q);
  out.labels.resize(q);
  Rng rng(seed);
  auto gauss = [&](float sigma) {
    return Vec3(static_cast<float>(rng.normal(0.0, sigma)), static_cast<float>(rng.normal(0.0, sigma)),
                static_cast<float>(rng.normal(0.0, sigma)));
  };
  int k = 0;
  for (int i = 0; i < s.uniform; ++i, ++k) {
    for (int a = 0; a < 3; ++a) out.points(a, k) = static_cast<float>(rng.uniform(s.volume_min[a], s.volume_max[a]));
  }
  const Cloud surface = sample_surface(mesh, s.near_surface + s.on_surface, rng());
  for (int i = 0; i < s.near_surface; ++i, ++k) out.points.col(k) = surface.col(i) + gauss(s.near_sigma);
  const int on_begin = k;
  for (int i = 0; i < s.on_surface; ++i, ++k) out.points.col(k) = surface.col(s.near_surface + i);
  if (with_guides) {
    for (int i = 0; i < s.near_guide; ++i, ++k) {
      const auto g = static_cast<Eigen::Index>(rng.below(static_cast<std::uint64_t>(guides.cols())));
      out.points.col(k) = guides.col(g) + gauss(s.guide_sigma);
    }
  }
  for (int i = 0; i < q; ++i) out.points.col(i) = out.points.col(i).cwiseMax(s.volume_min).cwiseMin(s.volume_max);
  const bool rescale = (s.label_scale.array() != 1.0f).any();
  TriangleMesh labelled;
  if (rescale) {
    labelled = mesh;
    labelled.vertices = s.label_scale.asDiagonal() * mesh.vertices;
  }
  const MeshDistanceGrid grid(rescale ? labelled : mesh, 2.0f * s.surface_threshold);
  for (int i = 0; i < q; ++i) {
    // On-surface samples are labelled by construction (unless clamping moved them).
    out.labels[i] =
        (i >= on_begin && i < on_begin + s.on_surface && (out.points.col(i).array() > s.volume_min.array()).all() &&
         (out.points.col(i).array() < s.volume_max.array()).all())
            ? 1.0f
            : surface_label(grid,
                            rescale ? Vec3(s.label_scale.cwiseProduct(out.points.col(i))) : Vec3(out.points.col(i)),
                            s.surface_threshold);
  }
  return out;
}

/// IoU(a * Y, b * Y) of a solid Y scaled about its centre by the factors a and b, taken as the
/// IoU of the scaled bounding boxes: prod(min(a, b)) / (prod(a) + prod(b) - prod(min(a, b))).
/// Exact for boxes; for other shapes it is a lower bound of the solid IoU (Eq. 2).
inline float scaled_iou(const Vec3& a, const Vec3& b) {
  CLUTTEREST_CHECK((a.array() > 0.0f).all() && (b.array() > 0.0f).all(), "scaled_iou: scale factors must be positive");
  const double inter = static_cast<double>(std::min(a.x(), b.x())) * std::min(a.y(), b.y()) * std::min(a.z(), b.z());
  const double va = static_cast<double>(a.x()) * a.y() * a.z();
  const double vb = static_cast<double>(b.x()) * b.y() * b.z();
  return static_cast<float>(inter / (va + vb - inter));
}

struct ScaleQuerySettings {
  int near = 192;  ///< truth * exp(N(0, near_sigma^2)) per axis
  int wide = 64;   ///< uniform in [factor_min, factor_max] per axis
  float near_sigma = 0.15f;
  float factor_min = 0.02f;
  float factor_max = 1.0f;
  float iou_threshold = 0.75f;  ///< Eq. (2)

  void validate() const {
    CLUTTEREST_CHECK(near >= 0 && wide >= 0 && near + wide > 0, "scale queries: counts must be >= 0");
    CLUTTEREST_CHECK(factor_min > 0.0f && factor_max > factor_min, "scale queries: need 0 < factor_min < factor_max");
    CLUTTEREST_CHECK(iou_threshold > 0.0f && iou_threshold <= 1.0f, "scale queries: iou_threshold must be in (0, 1]");
  }
};

/// Scale proposals around the true factors with labels IoU >= threshold (Eq. 2).
inline LabeledQueries scale_queries(const Vec3& truth, const ScaleQuerySettings& s, std::uint64_t seed) {
  s.validate();
  CLUTTEREST_CHECK(truth.allFinite() && (truth.array() > 0.0f).all(),
                   "scale_queries: true factors must be positive and finite");
  LabeledQueries out;
  const int q = s.near + s.wide;
  out.points.resize(3, q);
  out.labels.resize(q);
  Rng rng(seed);
  for (int i = 0; i < q; ++i) {
    Vec3 a;
    for (int k = 0; k < 3; ++k) {
      a[k] = i < s.near ? truth[k] * static_cast<float>(std::exp(rng.normal(0.0, s.near_sigma)))
                        : static_cast<float>(rng.uniform(s.factor_min, s.factor_max));
      a[k] = std::clamp(a[k], s.factor_min, s.factor_max);
    }
    out.points.col(i) = a;
    out.labels[i] = scaled_iou(a, truth) >= s.iou_threshold ? 1.0f : 0.0f;
  }
  return out;
}

}  // namespace clutterest
