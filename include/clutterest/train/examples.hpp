#pragma once
// From a rendered view to network training examples, with the exact input the prism-guided
// estimators (estimate/prism_guided.hpp) build at inference:
//   partial (world) -> extruded prism of the partial (geometry/prism.hpp, cloud construction)
//   -> object frame of the partial -> normalised units (nn/normalization.hpp)
//   scale network input: the prism points, normalised, with a 4th channel = 1 on the visible top
//                        and 0 on the inferred walls and bottom;
//   shape network input: the same points un-scaled by the scale factors (q = p / alpha).
// Targets: scale factors alpha = the true object's full extents in the object frame / scale
// (estimate/scale_estimator.hpp); shape labels on the true surface in the un-scaled frame.
//
// A PreparedView keeps what training needs of a view (a fixed subsample of the prism, the frame
// maps and the true mesh's pose) so views are rendered once; queries are drawn afresh per epoch.

#include "clutterest/nn/layers.hpp"
#include "clutterest/nn/normalization.hpp"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "clutterest/core/random.hpp"
#include "clutterest/estimate/network_input.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/geometry/object_frame.hpp"
#include "clutterest/geometry/prism.hpp"
#include "clutterest/objects/object_model.hpp"
#include "clutterest/train/labels.hpp"
#include "clutterest/train/trainer.hpp"

namespace clutterest {

/// What training keeps of one view.
struct PreparedView {
  int object = -1;
  std::string category;
  Vec3 deformation = Vec3::Ones();
  Pose pose = Pose::Identity();  ///< deformed object -> world (View::pose)
  Pose world_to_object = Pose::Identity();
  nn::Normalization normalization;
  Vec3 factors = Vec3::Ones();  ///< true scale factors (normalised units)
  Cloud prism;                  ///< stored subsample of the prism, normalised units
  std::vector<std::uint8_t> visible;

  /// The true surface in the normalised frame (object frame, then normalisation).
  TriangleMesh normalized_mesh(const std::vector<ObjectModel>& objects) const {
    TriangleMesh m = transformed(scaled(objects[static_cast<std::size_t>(object)].mesh, deformation), pose);
    m.vertices = normalization.normalize(transform(world_to_object, m.vertices));
    return m;
  }
};

/// The unit of the shape labels' shell width (ShapeQuerySettings::surface_threshold): the
/// un-scaled normalised units the queries live in, or metres on the object (docs/training.md,
/// "Two readings of the shell").
enum class ShellUnits { normalised, metres };

struct ExampleSettings {
  PrismInputSettings input;
  int stored_top = 768;  ///< prism points kept per view (top / inferred)
  int stored_inferred = 768;
  ShapeQuerySettings shape_queries = default_shape_queries();
  ScaleQuerySettings scale_queries = default_scale_queries();
  float factor_noise = 0.05f;  ///< log-normal noise on the factors used to un-scale (robustness)
  ShellUnits shell_units = ShellUnits::normalised;

  static ShapeQuerySettings default_shape_queries() {
    ShapeQuerySettings s;
    s.volume_min = Vec3::Constant(-0.6f);  // the shape refiner's clamp box
    s.volume_max = Vec3::Constant(0.6f);
    return s;
  }
  static ScaleQuerySettings default_scale_queries() {
    ScaleQuerySettings s;
    s.factor_min = 0.05f;  // the scale refiner's clamp box
    s.factor_max = 1.6f;
    return s;
  }
};

/// True scale factors: full extents of the true mesh in the object frame / normalisation scale.
inline Vec3 true_scale_factors(const TriangleMesh& world_mesh, const ObjectFrame& frame, const nn::Normalization& n) {
  const Cloud v = transform(frame.to_object(), world_mesh.vertices);
  return (v.rowwise().maxCoeff() - v.rowwise().minCoeff()) / n.scale;
}

/// Prepares a view (partial cloud, true mesh) for training; deterministic for a seed.
inline PreparedView prepare_view(const Cloud& partial_world, const TriangleMesh& true_world_mesh, int object,
                                 const std::string& category, const Vec3& deformation, const Pose& pose,
                                 const ExampleSettings& s, std::uint64_t seed) {
  const ObjectFrame frame = object_frame(partial_world);
  const NormalizedPrism np = normalized_prism(partial_world, frame, s.input);
  PreparedView p;
  p.object = object;
  p.category = category;
  p.deformation = deformation;
  p.pose = pose;
  p.world_to_object = frame.to_object();
  p.normalization = np.object.normalization;
  p.factors = true_scale_factors(true_world_mesh, frame, p.normalization);
  const auto pick = draw_prism_points(np.visible, s.stored_top, s.stored_inferred, seed);
  p.prism.resize(3, static_cast<Eigen::Index>(pick.size()));
  p.visible.resize(pick.size());
  for (std::size_t k = 0; k < pick.size(); ++k) {
    p.prism.col(static_cast<Eigen::Index>(k)) = np.points.col(pick[k]);
    p.visible[k] = np.visible[static_cast<std::size_t>(pick[k])];
  }
  return p;
}

/// Shape example of a prepared view for one epoch (seeded).
inline TrainingExample shape_example(const PreparedView& v, const std::vector<ObjectModel>& objects,
                                     const ExampleSettings& s, std::uint64_t seed) {
  Rng rng(seed);
  Vec3 alpha = v.factors;
  for (int k = 0; k < 3; ++k)
    alpha[k] = std::max(1e-3f, alpha[k] * static_cast<float>(std::exp(rng.normal(0.0, s.factor_noise))));
  const Vec3 inv = alpha.cwiseInverse();
  const Cloud q = inv.asDiagonal() * v.prism;
  const auto pick = draw_prism_points(v.visible, s.input.top_points, s.input.inferred_points, rng());
  TrainingExample e;
  e.input = prism_network_input(q, v.visible, pick);
  TriangleMesh m = v.normalized_mesh(objects);
  m.vertices = inv.asDiagonal() * m.vertices;
  ShapeQuerySettings qs = s.shape_queries;
  if (s.shell_units == ShellUnits::metres) qs.label_scale = alpha * v.normalization.scale;  // un-scaled -> metres
  const LabeledQueries lq = shape_queries(m, q, qs, rng());
  e.queries = lq.points;
  e.labels = lq.labels;
  return e;
}

/// Scale example of a prepared view for one epoch (seeded).
inline TrainingExample scale_example(const PreparedView& v, const ExampleSettings& s, std::uint64_t seed) {
  Rng rng(seed);
  const auto pick = draw_prism_points(v.visible, s.input.top_points, s.input.inferred_points, rng());
  TrainingExample e;
  e.input = prism_network_input(v.prism, v.visible, pick);
  const LabeledQueries lq = scale_queries(v.factors, s.scale_queries, rng());
  e.queries = lq.points;
  e.labels = lq.labels;
  return e;
}

}  // namespace clutterest
