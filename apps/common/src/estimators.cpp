#include "clutterest/estimate/prism_guided.hpp"

#include "clutterest_app/estimators.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string_view>
#include <type_traits>
#include <utility>

#include "clutterest/core/choice.hpp"
#include "clutterest/estimate/calibrated_scale.hpp"
#include "clutterest/estimate/calibrated_shape.hpp"
#include "clutterest/estimate/known_objects.hpp"
#include "clutterest/estimate/model_io.hpp"
#include "clutterest/estimate/passthrough.hpp"
#include "clutterest/estimate/union_shape.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest/pcl/registration.hpp"

namespace clutterest_app {

namespace {

/// What an estimator needs to load.
struct Inputs {
  std::string model_path;
  float converged_step = 0.0f;
  std::vector<clutterest::TriangleMesh> catalogue;
};

using Learned = clutterest::PrismGuidedShapeEstimator<>;
using LearnedScale = clutterest::PrismGuidedScaleEstimator<>;

// Each estimator: its name and label (the flag and its help), whether it reads a model file, what
// `load` builds, and its scale and shape estimates. The loaded estimators are shared (copies of a
// handle share the networks).

/// A scale and a shape estimator, loaded.
template <class Scale, class Shape>
struct Loaded {
  std::shared_ptr<const Scale> scale_est;
  std::shared_ptr<const Shape> shape_est;
  clutterest::ScaleEstimate scale(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                  std::uint64_t seed) const {
    return scale_est->estimate(p, f, seed);
  }
  clutterest::ShapeEstimate shape(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                  const clutterest::ScaleEstimate& s, std::uint64_t seed,
                                  const clutterest::Observation*) const {
    return shape_est->estimate(p, f, s, seed);
  }
};

/// The model file's networks, refined as prism-guided (the default) or as the paper states (its
/// presets).
struct LearnedEstimators : Loaded<LearnedScale, Learned> {
  static constexpr std::string_view name = "learned";
  static constexpr std::string_view label = "the model's prism-guided networks (the default until 2026-12-24)";
  static constexpr bool needs_model = true;
  std::optional<clutterest::PaperRefinement> paper;
  static std::vector<clutterest::Preset<LearnedEstimators>> presets() {
    return {{"paper", "the model with the paper's refinement, every iterate",
             [](LearnedEstimators& e) { e.paper = clutterest::PaperRefinement{}; }},
            {"paper-final", "the same, the final iterate only",
             [](LearnedEstimators& e) {
               clutterest::PaperRefinement r;
               r.keep = clutterest::Keep::final;
               e.paper = r;
             }},
            {"paper-seen", "the paper's refinement plus the observed points, the prism-guided scale",
             [](LearnedEstimators& e) {
               clutterest::PaperRefinement r;
               r.add_observed = true;
               r.prism_scale = true;
               e.paper = r;
             }}};
  }
  void load(const Inputs& in, const std::string& flag) {
    CLUTTEREST_CHECK(!in.model_path.empty(),
                     "estimator '" + flag + "' needs a model file (--model, or models/default.clt)");
    clutterest::PrismGuidedModel m = clutterest::load_prism_guided_model(in.model_path);
    clutterest::HyperSource scale(std::move(m.scale)), shape(std::move(m.shape));
    Learned s = paper ? clutterest::paper_shape_estimator(std::move(shape), *paper) : Learned(std::move(shape));
    s.refiner.settings.converged_step = in.converged_step;
    shape_est = std::make_shared<const Learned>(std::move(s));
    scale_est = std::make_shared<const LearnedScale>(paper ? clutterest::paper_scale_estimator(std::move(scale), *paper)
                                                           : LearnedScale(std::move(scale)));
  }
};

/// The prism-guided estimate together with the paper's accepted points (UnionShapeEstimator),
/// on the prism-guided scale; the paper's part is capped at as many points as the prism-guided
/// refinement has proposals, so that neither part outweighs the other in the completion; its
/// points count as guessed (U_shape at least 0.5), since they are mostly where nothing was seen.
struct UnionEstimators : Loaded<LearnedScale, clutterest::UnionShapeEstimator<Learned, Learned>> {
  static constexpr std::string_view name = "union";
  static constexpr std::string_view label =
      "the prism-guided estimate together with the paper's accepted points (U_shape at least 0.5), the prism-guided "
      "scale (the default on the morning of 2026-12-24)";
  static constexpr bool needs_model = true;
  float guessed_floor = 0.5f;            ///< UnionShapeEstimator::second_min_uncertainty
  Eigen::Index paper_proposals = 16384;  ///< PaperRefinement::proposals
  float paper_voxel = 0.0f;              ///< the paper part's Settings::subsample_voxel (0: a uniform draw)
  static std::vector<clutterest::Preset<UnionEstimators>> presets() {
    return {{"union-raw", "the same, the paper's points with their own U_shape (no floor; for calibration)",
             [](UnionEstimators& e) { e.guessed_floor = 0.0f; }}};
  }
  void load(const Inputs& in, const std::string& flag) {
    LearnedEstimators guided;
    guided.load(in, flag);
    clutterest::PaperRefinement r;
    r.max_points = guided.shape_est->settings.prism_proposals;  // equal shares (docs/training.md)
    r.proposals = paper_proposals;
    // The paper's refinement on the same networks (the source shares them), on guided's scale.
    Learned paper = clutterest::paper_shape_estimator(guided.shape_est->source, r);
    paper.refiner.settings.converged_step = in.converged_step;
    paper.settings.subsample_voxel = paper_voxel;
    scale_est = guided.scale_est;
    clutterest::UnionShapeEstimator<Learned, Learned> u(*guided.shape_est, std::move(paper));
    u.second_min_uncertainty = guessed_floor;  // 0.5: guessed, as the fallback prism (docs/training.md)
    shape_est = std::make_shared<const clutterest::UnionShapeEstimator<Learned, Learned>>(std::move(u));
  }
};

/// The measured U_shape of the union on the 2 mm field (docs/uncertainty.md, "A measured U_shape"):
/// per bin of its raw U_shape and of the distance to the nearest observed point, the rate of its
/// points farther than the 2 mm label shell from the true surface on development bin scenes
/// (seed 7000001, 10 hard scenes, 2.27 M points), made non-decreasing along both axes:
///   eval_shapes --occluded --scenes 10 --seed 7000001 --estimator union-raw --point-errors F
///   scripts/fit-point-calibration F
clutterest::PointCalibration union_calibration_2mm() {
  clutterest::PointCalibration c;
  c.u_edges = {0.0f, 0.02f, 0.05f, 0.1f, 0.2f, 0.3f, 0.5f, 0.8f};
  c.d_edges = {0.0f, 0.0005f, 0.002f, 0.005f, 0.01f, 0.02f, 0.04f};
  c.value = {0.000f, 0.000f, 0.121f, 0.121f, 0.121f, 0.121f, 0.426f,  //
             0.000f, 0.000f, 0.300f, 0.301f, 0.301f, 0.382f, 0.648f,  //
             0.000f, 0.000f, 0.430f, 0.478f, 0.491f, 0.529f, 0.731f,  //
             0.000f, 0.000f, 0.525f, 0.568f, 0.607f, 0.689f, 0.803f,  //
             0.000f, 0.000f, 0.623f, 0.647f, 0.697f, 0.761f, 0.893f,  //
             0.000f, 0.000f, 0.654f, 0.748f, 0.786f, 0.856f, 0.920f,  //
             0.000f, 0.000f, 0.686f, 0.804f, 0.809f, 0.878f, 0.920f,  //
             0.000f, 0.000f, 0.686f, 0.804f, 0.809f, 0.878f, 0.965f};
  return c;
}

/// The same measurement with the realistic sensor (docs/sensor.md) and the loop's processing of
/// its frames (the 4 px depth filter inside each mask), on the same development scenes (2.09 M
/// points), made non-decreasing along U_shape only: with a noisy sensor the nearest points are not
/// always the most certain (docs/uncertainty.md):
///   eval_shapes --occluded --scenes 10 --seed 7000001 --sensor realistic --estimator union-raw --point-errors F
///   scripts/fit-point-calibration F --monotone u
clutterest::PointCalibration union_calibration_2mm_realistic() {
  clutterest::PointCalibration c;
  c.u_edges = {0.0f, 0.02f, 0.05f, 0.1f, 0.2f, 0.3f, 0.5f, 0.8f};
  c.d_edges = {0.0f, 0.0005f, 0.002f, 0.005f, 0.01f, 0.02f, 0.04f};
  c.value = {0.021f, 0.014f, 0.253f, 0.126f, 0.130f, 0.132f, 0.275f,  //
             0.021f, 0.043f, 0.373f, 0.303f, 0.299f, 0.352f, 0.482f,  //
             0.021f, 0.086f, 0.531f, 0.544f, 0.510f, 0.544f, 0.629f,  //
             0.027f, 0.123f, 0.599f, 0.643f, 0.637f, 0.691f, 0.746f,  //
             0.027f, 0.164f, 0.627f, 0.643f, 0.637f, 0.691f, 0.810f,  //
             0.027f, 0.195f, 0.661f, 0.786f, 0.758f, 0.764f, 0.869f,  //
             0.027f, 0.207f, 0.684f, 0.898f, 0.887f, 0.834f, 0.869f,  //
             0.027f, 0.339f, 0.848f, 0.943f, 0.887f, 0.834f, 0.909f};
  return c;
}

/// The same measurement against the paper's label shell read in metres (5 mm, docs/training.md
/// "Two readings of the shell"): the rate of the union's points farther than 5 mm from the true
/// surface, on the same development scenes and points (docs/uncertainty.md, "The paper's shell
/// read in metres"):
///   eval_shapes --occluded --scenes 10 --seed 7000001 --estimator union-raw --point-errors F
///   scripts/fit-point-calibration F --shell 5
clutterest::PointCalibration union_calibration_5mm() {
  clutterest::PointCalibration c;
  c.u_edges = {0.0f, 0.02f, 0.05f, 0.1f, 0.2f, 0.3f, 0.5f, 0.8f};
  c.d_edges = {0.0f, 0.0005f, 0.002f, 0.005f, 0.01f, 0.02f, 0.04f};
  c.value = {0.000f, 0.000f, 0.000f, 0.045f, 0.045f, 0.056f, 0.395f,  //
             0.000f, 0.000f, 0.000f, 0.168f, 0.168f, 0.235f, 0.573f,  //
             0.000f, 0.000f, 0.000f, 0.255f, 0.293f, 0.341f, 0.625f,  //
             0.000f, 0.000f, 0.000f, 0.277f, 0.357f, 0.487f, 0.657f,  //
             0.000f, 0.000f, 0.000f, 0.277f, 0.401f, 0.524f, 0.787f,  //
             0.000f, 0.000f, 0.000f, 0.291f, 0.491f, 0.611f, 0.813f,  //
             0.000f, 0.000f, 0.000f, 0.332f, 0.491f, 0.611f, 0.813f,  //
             0.000f, 0.000f, 0.000f, 0.403f, 0.564f, 0.685f, 0.817f};
  return c;
}

/// The measured U_scale of the 2 mm field's prism-guided scale (docs/uncertainty.md, "A measured
/// U_scale"): per bin of its raw U_scale, the rate of objects whose scale misses Eq. (2)'s label
/// (IoU of the scaled boxes below 0.75) on development bin scenes (seed 7000001, 30 hard scenes,
/// 575 objects, the exact sensor), made non-decreasing:
///   eval_shapes --occluded --scenes 30 --seed 7000001 --estimator union-calibrated --json F
///   scripts/fit-scale-calibration F
clutterest::ScaleCalibration scale_calibration_2mm() {
  clutterest::ScaleCalibration c;
  c.u_edges = {0.0f, 0.0001f, 0.001f, 0.003f, 0.01f, 0.03f, 0.1f, 0.3f};
  c.value = {0.051f, 0.111f, 0.227f, 0.255f, 0.405f, 0.581f, 0.714f, 0.714f};
  return c;
}

using MeasuredScale = clutterest::CalibratedScaleEstimator<LearnedScale>;

/// The union with its U_shape measured instead of floored (CalibratedShapeEstimator); with a scale
/// table, its U_scale too (CalibratedScaleEstimator; without one the raw U_scale is kept).
struct CalibratedUnionEstimators
    : Loaded<MeasuredScale, clutterest::CalibratedShapeEstimator<clutterest::UnionShapeEstimator<Learned, Learned>>> {
  static constexpr std::string_view name = "union-calibrated";
  static constexpr std::string_view label =
      "the union, its U_shape measured by the raw U_shape and the distance to the nearest observed point, the default";
  static constexpr bool needs_model = true;
  Eigen::Index paper_proposals = 16384;                             ///< PaperRefinement::proposals
  float paper_voxel = 0.0f;                                         ///< UnionEstimators::paper_voxel
  clutterest::PointCalibration (*table)() = union_calibration_2mm;  ///< the sensor it was measured with
  clutterest::ScaleCalibration (*scale_table)() = nullptr;          ///< none: the raw U_scale
  static std::vector<clutterest::Preset<CalibratedUnionEstimators>> presets() {
    return {
        {"union-calibrated-4096",
         "the same with the paper's part refined from 4096 Gaussian proposals instead of 16384 (docs/uncertainty.md)",
         [](CalibratedUnionEstimators& e) { e.paper_proposals = 4096; }},
        {"union-calibrated-realistic",
         "the same, its U_shape measured with the realistic sensor and the 4 px depth filter (docs/uncertainty.md)",
         [](CalibratedUnionEstimators& e) { e.table = union_calibration_2mm_realistic; }},
        {"union-calibrated-scale",
         "the same points, U_shape and U_scale both measured (the exact sensor's tables, docs/uncertainty.md)",
         [](CalibratedUnionEstimators& e) { e.scale_table = scale_calibration_2mm; }},
        {"union-calibrated-spread",
         "the same, the paper's part capped by one point per 0.04-unit voxel first instead of a uniform draw "
         "(docs/training.md)",
         [](CalibratedUnionEstimators& e) { e.paper_voxel = 0.04f; }},
        {"union-calibrated-5mm",
         "the same points, U_shape measured against the paper's shell read in metres (5 mm, not 2; "
         "docs/uncertainty.md)",
         [](CalibratedUnionEstimators& e) { e.table = union_calibration_5mm; }}};
  }
  void load(const Inputs& in, const std::string& flag) {
    UnionEstimators raw;
    raw.guessed_floor = 0.0f;
    raw.paper_proposals = paper_proposals;
    raw.paper_voxel = paper_voxel;
    raw.load(in, flag);
    scale_est = std::make_shared<const MeasuredScale>(*raw.scale_est,
                                                      scale_table ? scale_table() : clutterest::ScaleCalibration{});
    shape_est =
        std::make_shared<const clutterest::CalibratedShapeEstimator<clutterest::UnionShapeEstimator<Learned, Learned>>>(
            *raw.shape_est, table());
  }
};

struct PrismEstimators : Loaded<clutterest::PrismScaleEstimator, clutterest::PrismShapeEstimator> {
  static constexpr std::string_view name = "prism";
  static constexpr std::string_view label = "the analytic prism field, no model";
  static constexpr bool needs_model = false;

  void load(const Inputs&, const std::string&) {
    scale_est = std::make_shared<const clutterest::PrismScaleEstimator>();
    shape_est = std::make_shared<const clutterest::PrismShapeEstimator>(clutterest::make_prism_shape_estimator());
  }
};

/// The catalogue's meshes fitted to the view; the learned estimator's scale, and its shape where
/// no fit is good.
struct KnownEstimators {
  static constexpr std::string_view name = "known";
  static constexpr std::string_view label = "the catalogue's meshes fitted to the view, the model where none fits";
  static constexpr bool needs_model = true;
  using Known = clutterest::KnownObjectsShapeEstimator<clutterest::IcpRegistration, Learned>;
  LearnedEstimators learned;
  std::shared_ptr<const Known> known;

  void load(Inputs& in, const std::string& flag) {
    learned.load(in, flag);
    std::vector<clutterest::TriangleMesh> catalogue = std::move(in.catalogue);
    if (catalogue.empty())
      for (clutterest::ObjectModel& o : clutterest::ycb_catalogue()) catalogue.push_back(std::move(o.mesh));
    clutterest::IcpRegistration reg;
    reg.settings.max_iterations = 20;
    known = std::make_shared<const Known>(std::move(catalogue), reg, *learned.shape_est);
  }
  clutterest::ScaleEstimate scale(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                  std::uint64_t seed) const {
    return learned.scale(p, f, seed);
  }
  clutterest::ShapeEstimate shape(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                  const clutterest::ScaleEstimate& s, std::uint64_t seed,
                                  const clutterest::Observation* view) const {
    return view ? known->estimate(p, f, s, seed, *view) : known->estimate(p, f, s, seed);
  }
};

struct PassthroughEstimators {
  static constexpr std::string_view name = "passthrough";
  static constexpr std::string_view label = "the observed points only";
  static constexpr bool needs_model = false;
  void load(const Inputs&, const std::string&) {}
  clutterest::ScaleEstimate scale(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                  std::uint64_t seed) const {
    return clutterest::PassthroughScale{}.estimate(p, f, seed);
  }
  clutterest::ShapeEstimate shape(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                  const clutterest::ScaleEstimate& s, std::uint64_t seed,
                                  const clutterest::Observation*) const {
    return clutterest::PassthroughShape{}.estimate(p, f, s, seed);
  }
};

using EstimatorChoice = clutterest::Choice<LearnedEstimators, UnionEstimators, CalibratedUnionEstimators,
                                           PrismEstimators, KnownEstimators, PassthroughEstimators>;

std::vector<clutterest::ChoiceEntry> entries(bool with_passthrough) {
  std::vector<clutterest::ChoiceEntry> out;
  for (clutterest::ChoiceEntry& e : EstimatorChoice::entries())
    if (with_passthrough || e.policy != PassthroughEstimators::name) out.push_back(std::move(e));
  return out;
}

std::string name_list() {
  std::string list;
  for (const std::string& n : estimator_names()) list += (list.empty() ? "" : ", ") + n;
  return list;
}

}  // namespace

struct Estimators::Impl {
  EstimatorChoice chosen;  ///< loaded
};

std::vector<std::string> estimator_names(bool with_passthrough) {
  std::vector<std::string> v;
  for (const clutterest::ChoiceEntry& e : entries(with_passthrough)) v.push_back(e.name);
  return v;
}

std::string estimator_help(bool with_passthrough) {
  std::string h;
  for (const clutterest::ChoiceEntry& e : entries(with_passthrough))
    h += (h.empty() ? "" : "; ") + e.name + ": " + e.label;
  return h + " (docs/results.md)";
}

bool estimator_needs_model(const std::string& name) {
  for (const clutterest::ChoiceEntry& e : EstimatorChoice::entries())
    if (e.name == name)
      return EstimatorChoice(name).visit([](const auto& p) { return std::decay_t<decltype(p)>::needs_model; });
  return false;
}

Estimators Estimators::make(const std::string& name, const std::string& model_path, float converged_step,
                            std::vector<clutterest::TriangleMesh> catalogue) {
  CLUTTEREST_CHECK(std::isfinite(converged_step) && converged_step >= 0.0f,
                   "estimators: converged_step must be >= 0 (0 = off)");
  const std::vector<std::string> names = estimator_names();
  CLUTTEREST_CHECK(std::find(names.begin(), names.end(), name) != names.end(),
                   "unknown estimator '" + name + "' (expected one of " + name_list() + ")");
  auto impl = std::make_shared<Impl>();
  impl->chosen = EstimatorChoice(name);
  Inputs in{model_path, converged_step, std::move(catalogue)};
  std::visit([&](auto& p) { p.load(in, name); }, impl->chosen.policy);
  Estimators e;
  e.name = name;
  e.impl = std::move(impl);
  return e;
}

clutterest::ScaleEstimate AnyScale::estimate(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                             std::uint64_t seed) const {
  CLUTTEREST_CHECK(est.impl != nullptr, "AnyScale: no estimators set");
  if (cache) {
    if (auto hit = cache->scale(p)) return *hit;
  }
  const clutterest::ScaleEstimate e = est.impl->chosen.visit([&](const auto& x) { return x.scale(p, f, seed); });
  if (cache) cache->put_scale(p, e);
  return e;
}

clutterest::ShapeEstimate AnyShape::estimate(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                             const clutterest::ScaleEstimate& s, std::uint64_t seed,
                                             const clutterest::Observation* view) const {
  CLUTTEREST_CHECK(est.impl != nullptr, "AnyShape: no estimators set");
  if (cache) {
    if (auto hit = cache->shape(p, s)) return *hit;
  }
  clutterest::ShapeEstimate e = est.impl->chosen.visit([&](const auto& x) { return x.shape(p, f, s, seed, view); });
  if (cache) cache->put_shape(p, s, e);
  return e;
}

clutterest::ShapeEstimate AnyShape::estimate(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                             const clutterest::ScaleEstimate& s, std::uint64_t seed) const {
  return estimate(p, f, s, seed, nullptr);
}

clutterest::ShapeEstimate AnyShape::estimate(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                             const clutterest::ScaleEstimate& s, std::uint64_t seed,
                                             const clutterest::Observation& view) const {
  return estimate(p, f, s, seed, &view);
}

}  // namespace clutterest_app
