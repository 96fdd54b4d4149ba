#include "clutterest/estimate/prism_guided.hpp"

#include "clutterest_app/estimators.hpp"

#include <cmath>
#include <utility>

#include "clutterest/estimate/known_objects.hpp"
#include "clutterest/estimate/model_io.hpp"
#include "clutterest/estimate/passthrough.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest/pcl/registration.hpp"

namespace clutterest_app {

struct Estimators::Impl {
  std::shared_ptr<const clutterest::PrismScaleEstimator> prism_scale;
  std::shared_ptr<const clutterest::PrismShapeEstimator> prism_shape;
  std::shared_ptr<const clutterest::PrismGuidedScaleEstimator<>> learned_scale;
  std::shared_ptr<const clutterest::PrismGuidedShapeEstimator<>> learned_shape;
  using Known =
      clutterest::KnownObjectsShapeEstimator<clutterest::IcpRegistration, clutterest::PrismGuidedShapeEstimator<>>;
  std::shared_ptr<const Known> known_shape;  ///< "known": the catalogue's meshes, the learned one as fallback
};

namespace {
struct Named {
  const char* name;
  const char* help;
};
constexpr Named kEstimators[] = {
    {"learned", "the model's prism-guided networks, the default"},
    {"paper", "the model with the paper's refinement, every iterate"},
    {"paper-final", "the same, the final iterate only"},
    {"prism", "the analytic prism field, no model"},
    {"known", "the catalogue's meshes fitted to the view, the model where none fits"},
    {"passthrough", "the observed points only"},
};
}  // namespace

std::vector<std::string> estimator_names(bool with_passthrough) {
  std::vector<std::string> v;
  for (const Named& n : kEstimators)
    if (with_passthrough || std::string(n.name) != "passthrough") v.push_back(n.name);
  return v;
}

std::string estimator_help(bool with_passthrough) {
  std::string h;
  for (const Named& n : kEstimators)
    if (with_passthrough || std::string(n.name) != "passthrough")
      h += (h.empty() ? "" : "; ") + std::string(n.name) + ": " + n.help;
  return h + " (docs/results.md)";
}

bool estimator_needs_model(const std::string& name) {
  return name == "learned" || name == "paper" || name == "paper-final" || name == "known";
}

Estimators Estimators::make(const std::string& name, const std::string& model_path, float converged_step,
                            std::vector<clutterest::TriangleMesh> catalogue) {
  CLUTTEREST_CHECK(std::isfinite(converged_step) && converged_step >= 0.0f,
                   "estimators: converged_step must be >= 0 (0 = off)");
  Estimators e;
  e.name = name;
  auto impl = std::make_shared<Impl>();
  if (name == "prism") {
    impl->prism_scale = std::make_shared<const clutterest::PrismScaleEstimator>();
    impl->prism_shape =
        std::make_shared<const clutterest::PrismShapeEstimator>(clutterest::make_prism_shape_estimator());
  } else if (estimator_needs_model(name)) {
    CLUTTEREST_CHECK(!model_path.empty(),
                     "estimator '" + name + "' needs a model file (--model, or models/default.clt)");
    clutterest::PrismGuidedModel m = clutterest::load_prism_guided_model(model_path);
    clutterest::HyperSource scale(std::move(m.scale)), shape(std::move(m.shape));
    const bool paper = name == "paper" || name == "paper-final";
    clutterest::PaperRefinement reading;
    if (name == "paper-final") reading.keep = clutterest::Keep::final;
    clutterest::PrismGuidedShapeEstimator<> shape_est =
        paper ? clutterest::paper_shape_estimator(std::move(shape), reading)
              : clutterest::PrismGuidedShapeEstimator<>(std::move(shape));
    shape_est.refiner.settings.converged_step = converged_step;
    if (name == "known") {
      if (catalogue.empty())
        for (clutterest::ObjectModel& o : clutterest::ycb_catalogue()) catalogue.push_back(std::move(o.mesh));
      clutterest::IcpRegistration reg;
      reg.settings.max_iterations = 20;
      impl->known_shape = std::make_shared<const Impl::Known>(std::move(catalogue), reg, shape_est);
    }
    impl->learned_shape = std::make_shared<const clutterest::PrismGuidedShapeEstimator<>>(std::move(shape_est));
    impl->learned_scale = paper ? std::make_shared<const clutterest::PrismGuidedScaleEstimator<>>(
                                      clutterest::paper_scale_estimator(std::move(scale), reading))
                                : std::make_shared<const clutterest::PrismGuidedScaleEstimator<>>(std::move(scale));
  } else if (name != "passthrough") {
    std::string list;
    for (const std::string& n : estimator_names()) list += (list.empty() ? "" : ", ") + n;
    throw clutterest::Error("unknown estimator '" + name + "' (expected one of " + list + ")");
  }
  e.impl = std::move(impl);
  return e;
}

clutterest::ScaleEstimate AnyScale::estimate(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                             std::uint64_t seed) const {
  CLUTTEREST_CHECK(est.impl != nullptr, "AnyScale: no estimators set");
  if (cache) {
    if (auto hit = cache->scale(p)) return *hit;
  }
  const Estimators::Impl& x = *est.impl;
  clutterest::ScaleEstimate e = x.prism_scale     ? x.prism_scale->estimate(p, f, seed)
                                : x.learned_scale ? x.learned_scale->estimate(p, f, seed)
                                                  : clutterest::PassthroughScale{}.estimate(p, f, seed);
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
  const Estimators::Impl& x = *est.impl;
  clutterest::ShapeEstimate e =
      x.prism_shape   ? x.prism_shape->estimate(p, f, s, seed)
      : x.known_shape ? (view ? x.known_shape->estimate(p, f, s, seed, *view) : x.known_shape->estimate(p, f, s, seed))
      : x.learned_shape ? x.learned_shape->estimate(p, f, s, seed)
                        : clutterest::PassthroughShape{}.estimate(p, f, s, seed);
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
