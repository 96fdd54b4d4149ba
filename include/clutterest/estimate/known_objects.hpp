#pragma once
// The known-objects reference estimator: what a warehouse that knows its items would run. The
// partial view is fitted with every catalogue mesh, each fit judged by how far the observed points
// lie from it and, when the view is given, by the free-space rule (sensing/free_space.hpp: a fit
// may not put surface where the camera saw through). The best fit's surface is the completion,
// with U_shape from its residuals; where no fit is good enough the fallback estimator (the
// learned one in the programs) answers and the estimate says so (`fallback`).
//
// The search, per catalogue mesh: 24 axis-aligned orientations times `yaw_steps` yaws, each placed
// with its top at the partial's top and its seen-from-above centroid at the partial's, moved by a
// few nearest-point translation steps and scored (a truncated quadratic of the distance to the
// sampled surface). The best `poses_per_model` poses of each mesh, `candidates` of them in all,
// are refined by a `Registration` policy (PCL's ICP in the programs), then the scale is chosen
// among steps around the registration's by the same judgement (a partial view fits inside any
// larger face: only the free-space rule says a mesh is too large).
// Not the paper's method: a reference that says how much of the loop's error is the estimator's.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/estimate/estimate.hpp"
#include "clutterest/geometry/kdtree.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/geometry/registration.hpp"
#include "clutterest/geometry/sampling.hpp"
#include "clutterest/sensing/free_space.hpp"
#include "clutterest/sensing/observation.hpp"

namespace clutterest {

struct KnownObjectsSettings {
  Eigen::Index model_samples = 4096;         ///< surface samples per mesh: the registration's target
  Eigen::Index screen_samples = 1024;        ///< of them, the first ones: the screening's kd-tree
  Eigen::Index output_points = 4096;         ///< points of the completion (of the fitted surface)
  Eigen::Index fit_points = 128;             ///< partial points the screening reads (an even stride)
  Eigen::Index refine_points = 512;          ///< partial points the registration and the judgement read
  int yaw_steps = 6;                         ///< yaws in [0, 90 deg) composed with the 24 axis rotations
  int screen_iterations = 2;                 ///< nearest-point translation steps per screened pose
  int poses_per_model = 2;                   ///< best screened poses kept per mesh ...
  int candidates = 6;                        ///< ... of which the best this many are refined
  float screen_inlier = 0.01f;               ///< m: radius of the screening's truncated quadratic
  float min_tilt = 0.1f;                     ///< rad: a partial whose plane leans more is also tried tilted
  float height_slack = 0.015f;               ///< m: a pose may reach this far below the table
  float inlier_distance = 0.004f;            ///< m: a partial point within it of the fit is an inlier
  float max_residual = 0.003f;               ///< m: accepted when the mean distance is at most this ...
  float min_inliers = 0.9f;                  ///< ... at least this share of the partial are inliers ...
  float max_free = 0.1f;                     ///< ... and at most this share of the fit is in free space
  float min_scale = 0.9f, max_scale = 1.1f;  ///< the fitted mesh's scale, its range
  int scale_steps = 4;                       ///< scales judged: the registration's times 1 + k scale_step,
  float scale_step = 0.025f;                 ///< |k| <= scale_steps (clamped to the range)
  float free_weight = 0.02f;                 ///< m: score = mean distance + free_weight * free share
  FreeSpaceSettings free_space;
  std::uint64_t seed = 1;  ///< surface sampling of the meshes

  void validate() const {
    CLUTTEREST_CHECK(model_samples >= 16 && screen_samples >= 16 && screen_samples <= model_samples,
                     "KnownObjectsSettings: need 16 <= screen_samples <= model_samples");
    CLUTTEREST_CHECK(output_points >= 1 && fit_points >= 3 && refine_points >= fit_points,
                     "KnownObjectsSettings: need output_points >= 1 and 3 <= fit_points <= refine_points");
    CLUTTEREST_CHECK(yaw_steps >= 1 && yaw_steps <= 90, "KnownObjectsSettings: yaw_steps must be in [1, 90]");
    CLUTTEREST_CHECK(screen_iterations >= 0 && screen_iterations <= 50,
                     "KnownObjectsSettings: screen_iterations must be in [0, 50]");
    CLUTTEREST_CHECK(candidates >= 1 && poses_per_model >= 1,
                     "KnownObjectsSettings: candidates and poses_per_model must be >= 1");
    for (float v : {screen_inlier, inlier_distance, max_residual})
      CLUTTEREST_CHECK(v > 0.0f && std::isfinite(v), "KnownObjectsSettings: distances must be positive and finite");
    CLUTTEREST_CHECK(std::isfinite(height_slack) && height_slack >= 0.0f,
                     "KnownObjectsSettings: height_slack must be >= 0");
    CLUTTEREST_CHECK(min_inliers >= 0.0f && min_inliers <= 1.0f && max_free >= 0.0f && max_free <= 1.0f,
                     "KnownObjectsSettings: min_inliers and max_free must be in [0, 1]");
    CLUTTEREST_CHECK(min_scale > 0.0f && min_scale <= 1.0f && max_scale >= 1.0f && std::isfinite(max_scale),
                     "KnownObjectsSettings: need 0 < min_scale <= 1 <= max_scale");
    CLUTTEREST_CHECK(std::isfinite(free_weight) && free_weight >= 0.0f,
                     "KnownObjectsSettings: free_weight must be >= 0");
    CLUTTEREST_CHECK(scale_steps >= 0 && scale_steps <= 20 && scale_step >= 0.0f && scale_step < 0.5f,
                     "KnownObjectsSettings: need scale_steps in [0, 20] and scale_step in [0, 0.5)");
    free_space.validate();
  }
};

/// One catalogue mesh fitted to a partial view.
struct KnownFit {
  int model = -1;                ///< catalogue index; -1: no fit
  Pose pose = Pose::Identity();  ///< mesh frame -> world (rigid part)
  float scale = 1.0f;            ///< world point = pose * (scale * mesh point)
  float residual =
      std::numeric_limits<float>::infinity();  ///< m: mean distance of the partial to the fit (truncated at 1 cm)
  float inliers = 0.0f;                        ///< share of the partial within inlier_distance of the fit
  float free = 0.0f;  ///< share of the fitted surface in observed free space (0 without a view)
  float score = std::numeric_limits<float>::infinity();  ///< residual + free_weight * free
  bool accepted = false;                                 ///< within every limit of the settings
};

namespace detail {

/// The 24 rotations that map the coordinate axes onto signed coordinate axes.
inline std::vector<Mat3> axis_rotations() {
  std::vector<Mat3> out;
  const std::array<std::array<int, 3>, 6> perms{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (const auto& p : perms)
    for (int signs = 0; signs < 8; ++signs) {
      Mat3 r = Mat3::Zero();
      for (int row = 0; row < 3; ++row) r(row, p[static_cast<std::size_t>(row)]) = (signs >> row) & 1 ? -1.0f : 1.0f;
      if (r.determinant() > 0.0f) out.push_back(r);
    }
  return out;
}

/// Every `stride`-th column of `c`, at most `n` of them (an even spread, deterministic).
inline Cloud even_subsample(const Cloud& c, Eigen::Index n) {
  if (c.cols() <= n) return c;
  Cloud out(3, n);
  for (Eigen::Index i = 0; i < n; ++i) out.col(i) = c.col(i * c.cols() / n);
  return out;
}

}  // namespace detail

template <Registration Reg, ShapeEstimatorLike Fallback>
class KnownObjectsShapeEstimator {
 public:
  KnownObjectsShapeEstimator(std::vector<TriangleMesh> meshes, Reg registration, Fallback fallback,
                             KnownObjectsSettings settings = {})
      : registration_(std::move(registration)), fallback_(std::move(fallback)), settings_(settings) {
    settings_.validate();
    CLUTTEREST_CHECK(!meshes.empty(), "KnownObjectsShapeEstimator: the catalogue is empty");
    const std::vector<Mat3> axes = detail::axis_rotations();
    for (int y = 0; y < settings_.yaw_steps; ++y) {
      const float yaw = static_cast<float>(y) * 1.57079632679489662f / static_cast<float>(settings_.yaw_steps);
      const Mat3 rz = Eigen::AngleAxisf(yaw, Vec3::UnitZ()).toRotationMatrix();
      for (const Mat3& a : axes) rotations_.push_back(rz * a);
    }
    for (std::size_t m = 0; m < meshes.size(); ++m) {
      check_mesh(meshes[m], "KnownObjectsShapeEstimator: mesh " + std::to_string(m));
      auto model = std::make_shared<Model>();
      SurfaceSamples ss =
          sample_surface_with_normals(meshes[m], settings_.model_samples, derive_seed(settings_.seed, m));
      model->samples = std::move(ss.points);
      model->normals = std::move(ss.normals);
      model->output = model->samples.leftCols(std::min(settings_.output_points, settings_.model_samples));
      model->screen = std::make_shared<KdTree>(Cloud(model->samples.leftCols(settings_.screen_samples)));
      model->full = std::make_shared<KdTree>(model->samples);
      const float area = static_cast<float>(face_areas(meshes[m]).sum());
      model->screen_spacing = std::sqrt(area / static_cast<float>(settings_.screen_samples));
      model->full_spacing = std::sqrt(area / static_cast<float>(settings_.model_samples));
      for (const Mat3& r : rotations_) model->poses.push_back(view_from_above(r * model->samples));
      models_.push_back(std::move(model));
    }
  }

  const KnownObjectsSettings& settings() const { return settings_; }
  std::size_t catalogue_size() const { return models_.size(); }
  const Fallback& fallback() const { return fallback_; }

  /// The refined candidates, best score first (at most `candidates`, a mesh may appear with
  /// several poses); `view` (may be null) adds
  /// the free-space judgement.
  std::vector<KnownFit> fits(const Cloud& partial, const Observation* view) const {
    check_cloud(partial, "KnownObjectsShapeEstimator: partial cloud", 3);
    const Cloud q = detail::even_subsample(partial, settings_.fit_points);
    const Cloud judge = detail::even_subsample(partial, settings_.refine_points);
    const Vec3 centroid = q.rowwise().mean();
    const float top = q.row(2).maxCoeff();
    // A leaning object: the rotations again, tilted so that their z follows the normal of the
    // partial's best-fit plane (an object resting on others seldom lies flat).
    std::vector<Mat3> tilts{Mat3::Identity()};
    {
      const Cloud c = q.colwise() - centroid;
      const Eigen::SelfAdjointEigenSolver<Mat3> eig(c * c.transpose());
      Vec3 n = eig.eigenvectors().col(0);
      if (n.z() < 0.0f) n = -n;
      if (n.z() < std::cos(settings_.min_tilt))
        tilts.push_back(Eigen::Quaternionf::FromTwoVectors(Vec3::UnitZ(), n).toRotationMatrix());
    }
    // The best screened poses of each mesh.
    std::vector<std::pair<float, std::pair<std::size_t, Pose>>> best;
    for (std::size_t m = 0; m < models_.size(); ++m) {
      std::vector<std::pair<float, std::pair<std::size_t, Pose>>> own;
      for (std::size_t t = 0; t < tilts.size(); ++t)
        for (std::size_t r = 0; r < rotations_.size(); ++r) {
          const Mat3 rot = tilts[t] * rotations_[r];
          const SeenFromAbove s = t == 0 ? models_[m]->poses[r] : view_from_above(rot * models_[m]->screen->points());
          if (top - s.height < -settings_.height_slack) continue;  // would reach below the table
          Pose p = Pose::Identity();                               // mesh -> world
          p.linear() = rot;
          p.translation() = Vec3(centroid.x() - s.centroid.x(), centroid.y() - s.centroid.y(), top - s.top);
          const float cost = screen(q, *models_[m], p);
          own.push_back({cost, {t * rotations_.size() + r, p}});
        }
      const std::size_t keep = std::min(own.size(), static_cast<std::size_t>(settings_.poses_per_model));
      std::partial_sort(own.begin(), own.begin() + static_cast<std::ptrdiff_t>(keep), own.end(),
                        [](const auto& a, const auto& b) {
                          return a.first < b.first || (a.first == b.first && a.second.first < b.second.first);
                        });
      for (std::size_t k = 0; k < keep; ++k) best.push_back({own[k].first, {m, own[k].second.second}});
    }
    std::sort(best.begin(), best.end(), [](const auto& a, const auto& b) {
      return a.first < b.first || (a.first == b.first && a.second.first < b.second.first);
    });
    if (best.size() > static_cast<std::size_t>(settings_.candidates))
      best.resize(static_cast<std::size_t>(settings_.candidates));
    std::vector<KnownFit> out;
    for (const auto& [cost, mp] : best) out.push_back(refine(judge, mp.first, mp.second, view));
    // std::sort, not stable_sort: its buffer would not keep Pose's alignment. Ties: lower index.
    std::sort(out.begin(), out.end(), [](const KnownFit& a, const KnownFit& b) {
      return a.score < b.score || (a.score == b.score && a.model < b.model);
    });
    return out;
  }

  /// The best fit (model -1 when none could be placed).
  KnownFit fit(const Cloud& partial, const Observation* view) const {
    const std::vector<KnownFit> f = fits(partial, view);
    return f.empty() ? KnownFit{} : f.front();
  }

  /// The fitted surface of `f` in the world, `output_points` points.
  Cloud surface(const KnownFit& f) const {
    CLUTTEREST_CHECK(f.model >= 0 && static_cast<std::size_t>(f.model) < models_.size(),
                     "KnownObjectsShapeEstimator: fit of an unknown model " + std::to_string(f.model));
    return transform(f.pose, Cloud(f.scale * models_[static_cast<std::size_t>(f.model)]->output));
  }

  /// Without the view: the fits are judged by their residual alone.
  ShapeEstimate estimate(const Cloud& partial, const ObjectFrame& frame, const ScaleEstimate& scale,
                         std::uint64_t seed) const {
    return answer(fit(partial, nullptr), partial, frame, scale, seed);
  }

  /// With the view: fits that put surface where the camera saw through lose.
  ShapeEstimate estimate(const Cloud& partial, const ObjectFrame& frame, const ScaleEstimate& scale, std::uint64_t seed,
                         const Observation& view) const {
    return answer(fit(partial, &view), partial, frame, scale, seed);
  }

 private:
  struct SeenFromAbove {
    Vec3 centroid = Vec3::Zero();  ///< of the points a camera above would see (rotated mesh frame)
    float top = 0.0f;              ///< highest z, rotated mesh frame
    float height = 0.0f;           ///< top - lowest z
  };
  struct Model {
    Cloud samples, normals, output;
    std::shared_ptr<KdTree> screen, full;
    float screen_spacing = 0.0f, full_spacing = 0.0f;  ///< m: mean distance between neighbouring samples
    std::vector<SeenFromAbove> poses;                  ///< one per rotation
  };

  /// Squared distance from `p` (mesh frame) to the sampled surface: along the nearest sample's
  /// normal, plus what lies beyond `spacing` across it (so a point on a face between samples
  /// is at 0, and one past the face's edge is not).
  static float surface_distance2(const KdTree& tree, const Cloud& normals, float spacing, const Vec3& p) {
    const Neighbor n = tree.nearest(p);
    const Vec3 e = p - Vec3(tree.points().col(n.index));
    const float along = normals.col(n.index).dot(e);
    const float across = std::sqrt(std::max(0.0f, n.squared_distance - along * along));
    const float beyond = std::max(0.0f, across - spacing);
    return along * along + beyond * beyond;
  }

  static SeenFromAbove view_from_above(const Cloud& pts) {
    // The highest points per 5 mm cell (within 3 mm of the cell's top) stand for what a camera
    // above sees of the object.
    constexpr float cell = 0.005f, depth = 0.003f;
    const Vec3 lo = pts.rowwise().minCoeff(), hi = pts.rowwise().maxCoeff();
    const int nx = static_cast<int>((hi.x() - lo.x()) / cell) + 1, ny = static_cast<int>((hi.y() - lo.y()) / cell) + 1;
    std::vector<float> z(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny),
                         -std::numeric_limits<float>::infinity());
    auto index = [&](Eigen::Index i) {
      const int x = std::min(nx - 1, static_cast<int>((pts(0, i) - lo.x()) / cell));
      const int y = std::min(ny - 1, static_cast<int>((pts(1, i) - lo.y()) / cell));
      return static_cast<std::size_t>(y) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(x);
    };
    for (Eigen::Index i = 0; i < pts.cols(); ++i) z[index(i)] = std::max(z[index(i)], pts(2, i));
    Vec3 sum = Vec3::Zero();
    Eigen::Index n = 0;
    for (Eigen::Index i = 0; i < pts.cols(); ++i)
      if (pts(2, i) >= z[index(i)] - depth) sum += pts.col(i), ++n;
    SeenFromAbove s;
    s.centroid = sum / static_cast<float>(std::max<Eigen::Index>(n, 1));
    s.top = hi.z();
    s.height = hi.z() - lo.z();
    return s;
  }

  /// A few translation steps towards the nearest mesh points, then the truncated quadratic of
  /// the surface distance.
  float screen(const Cloud& q, const Model& model, Pose& mesh_to_world) const {
    const KdTree& tree = *model.screen;
    const float r2 = settings_.screen_inlier * settings_.screen_inlier;
    for (int it = 0;; ++it) {
      const Pose to_mesh = mesh_to_world.inverse(Eigen::Isometry);
      if (it == settings_.screen_iterations) {
        double cost = 0.0;
        for (Eigen::Index i = 0; i < q.cols(); ++i)
          cost += std::min(1.0f,
                           surface_distance2(tree, model.normals, model.screen_spacing, to_mesh * Vec3(q.col(i))) / r2);
        return static_cast<float>(cost / static_cast<double>(q.cols()));
      }
      Vec3 shift = Vec3::Zero();
      Eigen::Index pairs = 0;
      for (Eigen::Index i = 0; i < q.cols(); ++i) {
        const Vec3 pm = to_mesh * Vec3(q.col(i));
        const Neighbor n = tree.nearest(pm);
        if (n.squared_distance <= 4.0f * r2) {
          shift += mesh_to_world.linear() * (pm - Vec3(tree.points().col(n.index)));
          ++pairs;
        }
      }
      if (pairs == 0) return 1.0f;
      mesh_to_world.translation() += shift / static_cast<float>(pairs);
    }
  }

  KnownFit refine(const Cloud& judge, std::size_t m, const Pose& mesh_to_world, const Observation* view) const {
    const Model& model = *models_[m];
    KnownFit f;
    f.model = static_cast<int>(m);
    // The registration maps the partial into the mesh frame: mesh ~ T * (s * partial).
    const RegistrationResult r = registration_.align(judge, model.samples, mesh_to_world.inverse(Eigen::Isometry));
    if (!r.converged || !r.transform.matrix().allFinite() || !(r.scale > 0.0f)) {
      f.pose = mesh_to_world;
    } else {
      f.scale = 1.0f / r.scale;
      f.pose = r.transform.inverse(Eigen::Isometry);  // world ~ T^-1 * mesh / s = pose * (scale * mesh)
      f.pose.translation() *= f.scale;
    }
    // The scale: from a view a patch fits inside any larger face, so the steps around the
    // registration's are judged with the free-space rule too (which a mesh too large breaks).
    const float base = std::clamp(f.scale, settings_.min_scale, settings_.max_scale);
    KnownFit best;
    for (int k = -settings_.scale_steps; k <= settings_.scale_steps; ++k) {
      KnownFit g = f;
      g.scale = std::clamp(base * (1.0f + static_cast<float>(k) * settings_.scale_step), settings_.min_scale,
                           settings_.max_scale);
      recentre(g, judge);
      assess(g, judge, view);
      if (g.score < best.score) best = g;
    }
    return best;
  }

  /// A few translation steps of `f` towards the nearest surface points (after a scale change).
  void recentre(KnownFit& f, const Cloud& judge) const {
    const Model& model = *models_[static_cast<std::size_t>(f.model)];
    const float r2 = 4.0f * settings_.inlier_distance * settings_.inlier_distance;
    for (int it = 0; it < settings_.screen_iterations + 1; ++it) {
      const Pose to_mesh = f.pose.inverse(Eigen::Isometry);
      Vec3 shift = Vec3::Zero();
      Eigen::Index pairs = 0;
      for (Eigen::Index i = 0; i < judge.cols(); ++i) {
        const Vec3 pm = (to_mesh * Vec3(judge.col(i))) / f.scale;
        const Neighbor n = model.full->nearest(pm);
        if (n.squared_distance * f.scale * f.scale > r2) continue;
        const Vec3 nrm = model.normals.col(n.index);
        shift += f.pose.linear() * (f.scale * nrm.dot(pm - Vec3(model.full->points().col(n.index))) * nrm);
        ++pairs;
      }
      if (pairs == 0) return;
      f.pose.translation() += shift / static_cast<float>(pairs);
    }
  }

  /// The residuals of `f` (distance, inliers, free-space share), its score and verdict.
  void assess(KnownFit& f, const Cloud& judge, const Observation* view) const {
    const Model& model = *models_[static_cast<std::size_t>(f.model)];
    const Pose to_mesh = f.pose.inverse(Eigen::Isometry);
    const float cap = 0.01f, in2 = settings_.inlier_distance * settings_.inlier_distance;
    double sum = 0.0;
    Eigen::Index in = 0;
    for (Eigen::Index i = 0; i < judge.cols(); ++i) {
      const Vec3 pm = (to_mesh * Vec3(judge.col(i))) / f.scale;
      const float d2 = surface_distance2(*model.full, model.normals, model.full_spacing, pm) * f.scale * f.scale;
      sum += std::min(cap, std::sqrt(d2));
      in += d2 <= in2;
    }
    f.residual = static_cast<float>(sum / static_cast<double>(judge.cols()));
    f.inliers = static_cast<float>(in) / static_cast<float>(judge.cols());
    f.free = 0.0f;
    if (view != nullptr) {
      const std::vector<Space> s = classify_space(surface(f), view->depth, view->camera, settings_.free_space);
      f.free = static_cast<float>(std::count(s.begin(), s.end(), Space::free)) / static_cast<float>(s.size());
    }
    f.score = f.residual + settings_.free_weight * f.free;
    f.accepted = f.residual <= settings_.max_residual && f.inliers >= settings_.min_inliers &&
                 f.free <= settings_.max_free && f.scale >= settings_.min_scale && f.scale <= settings_.max_scale;
  }

  ShapeEstimate answer(const KnownFit& f, const Cloud& partial, const ObjectFrame& frame, const ScaleEstimate& scale,
                       std::uint64_t seed) const {
    if (!f.accepted) {
      ShapeEstimate e = fallback_.estimate(partial, frame, scale, seed);
      e.fallback = true;
      return e;
    }
    ShapeEstimate e;
    e.points = surface(f);
    // U_shape from the residuals, the distance and the free-space share: 0 for a perfect fit, 1
    // at the acceptance limit.
    const float u = std::max(f.residual / settings_.max_residual, f.free / settings_.max_free);
    e.uncertainty = Scalars::Constant(e.points.cols(), std::min(1.0f, u));
    e.accepted = e.points.cols();
    return e;
  }

  Reg registration_;
  Fallback fallback_;
  KnownObjectsSettings settings_;
  std::vector<Mat3> rotations_;
  std::vector<std::shared_ptr<const Model>> models_;
};

}  // namespace clutterest
