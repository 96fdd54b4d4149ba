#pragma once
// The scale and shape estimators a program chooses at run time, behind the explorer's
// compile-time policies (AnyScale, AnyShape):
//   learned      the prism-guided hyper-networks of a model file (models/default.clt; the
//                shipped default of every program, docs/results.md)
//   prism        the classical estimator: the analytic prism field (no network)
//   passthrough  the observed points only (no completion), for debugging
// With a cache (estimate_cache.hpp) an object whose partial cloud did not change keeps its
// estimate.

#include "clutterest/estimate/prism_guided.hpp"  // first: Eigen under the nn pragma

#include <memory>
#include <string>
#include <utility>

#include "clutterest/estimate/passthrough.hpp"
#include "clutterest/train/model_io.hpp"
#include "clutterest_app/estimate_cache.hpp"

namespace clutterest_app {

struct Estimators {
  std::string name = "prism";
  std::shared_ptr<const clutterest::PrismScaleEstimator> prism_scale;
  std::shared_ptr<const clutterest::PrismShapeEstimator> prism_shape;
  std::shared_ptr<const clutterest::PrismGuidedScaleEstimator<>> learned_scale;
  std::shared_ptr<const clutterest::PrismGuidedShapeEstimator<>> learned_shape;

  /// `name` is learned, prism or passthrough; `model_path` is needed for learned.
  static Estimators make(const std::string& name, const std::string& model_path) {
    Estimators e;
    e.name = name;
    if (name == "prism") {
      e.prism_scale = std::make_shared<const clutterest::PrismScaleEstimator>();
      e.prism_shape =
          std::make_shared<const clutterest::PrismShapeEstimator>(clutterest::make_prism_shape_estimator());
    } else if (name == "learned") {
      CLUTTEREST_CHECK(!model_path.empty(),
                       "estimator 'learned' needs a model file (--model, or models/default.clt)");
      clutterest::PrismGuidedModel m = clutterest::load_prism_guided_model(model_path);
      e.learned_scale = std::make_shared<const clutterest::PrismGuidedScaleEstimator<>>(
          clutterest::HyperSource(std::move(m.scale)));
      e.learned_shape = std::make_shared<const clutterest::PrismGuidedShapeEstimator<>>(
          clutterest::HyperSource(std::move(m.shape)));
    } else if (name != "passthrough") {
      throw clutterest::Error("unknown estimator '" + name + "' (expected learned, prism or passthrough)");
    }
    return e;
  }
};

/// The chosen scale estimator; with `cache`, an unchanged partial cloud keeps its estimate.
struct AnyScale {
  const Estimators* est = nullptr;
  std::shared_ptr<EstimateCache> cache;
  clutterest::ScaleEstimate estimate(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                     std::uint64_t seed) const {
    CLUTTEREST_CHECK(est != nullptr, "AnyScale: no estimators set");
    if (cache) {
      if (auto hit = cache->scale(p)) return *hit;
    }
    clutterest::ScaleEstimate e = est->prism_scale    ? est->prism_scale->estimate(p, f, seed)
                                  : est->learned_scale ? est->learned_scale->estimate(p, f, seed)
                                                       : clutterest::PassthroughScale{}.estimate(p, f, seed);
    if (cache) cache->put_scale(p, e);
    return e;
  }
};

/// The chosen shape estimator; with `cache`, an unchanged partial cloud keeps its estimate.
struct AnyShape {
  const Estimators* est = nullptr;
  std::shared_ptr<EstimateCache> cache;
  clutterest::ShapeEstimate estimate(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                     const clutterest::ScaleEstimate& s, std::uint64_t seed) const {
    CLUTTEREST_CHECK(est != nullptr, "AnyShape: no estimators set");
    if (cache) {
      if (auto hit = cache->shape(p, s)) return *hit;
    }
    clutterest::ShapeEstimate e = est->prism_shape    ? est->prism_shape->estimate(p, f, s, seed)
                                  : est->learned_shape ? est->learned_shape->estimate(p, f, s, seed)
                                                       : clutterest::PassthroughShape{}.estimate(p, f, s, seed);
    if (cache) cache->put_shape(p, s, e);
    return e;
  }
};

}  // namespace clutterest_app
