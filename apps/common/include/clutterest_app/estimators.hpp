#pragma once
// The scale and shape estimators a program chooses at run time, behind the explorer's
// compile-time policies (AnyScale, AnyShape):
//   learned      the prism-guided hyper-networks of a model file (models/default.clt; every
//                program's default until 2026-12-24, docs/results.md)
//   paper        the same networks with the paper's refinement (Gaussian proposals, Adam lr 0.1,
//                20 iterations, a point kept when 1 - g < 0.2 at any iterate; prism_guided.hpp,
//                paper_shape_estimator)
//   paper-final  the same, the other reading: only the final iterate is a candidate
//   paper-seen   the paper's refinement plus two additions: the observed points are returned
//                too, and the scale is the prism-guided one (PaperRefinement::add_observed,
//                prism_scale)
//   union        the prism-guided estimate together with the paper's accepted points (learned's
//                points, then paper's without the observed ones, marked U >= 0.5;
//                estimate/union_shape.hpp): every program's default since 2026-12-24
//                (docs/training.md)
//   prism        the classical estimator: the analytic prism field (no network)
//   known        the known-objects reference (estimate/known_objects.hpp): each catalogue mesh
//                fitted to the view (PCL's scaled ICP, the free-space rule), the best fit
//                returned; the learned estimator where no fit is good (marked `fallback`)
//   passthrough  the observed points only (no completion), for debugging
// They are one run-time choice (core/choice.hpp, in estimators.cpp): paper, paper-final and
// paper-seen are presets of learned, and the names, help texts and errors below come from the
// choice's entries.
// With a cache (estimate_cache.hpp) an object whose partial cloud did not change keeps its
// estimate. The estimators are compiled once, in clutterest_app's estimators.cpp: a program that
// includes this header does not instantiate the networks and the refiner again.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "clutterest/estimate/estimate.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/sensing/observation.hpp"
#include "clutterest_app/default_estimator.hpp"
#include "clutterest_app/estimate_cache.hpp"

namespace clutterest_app {

/// Every estimator name above, in that order; without passthrough when `with_passthrough` is
/// false (programs that score completions). One list for every program's flag.
std::vector<std::string> estimator_names(bool with_passthrough = true);

/// One line per estimator of estimator_names(with_passthrough): the help text of every --estimator.
std::string estimator_help(bool with_passthrough = true);

/// Whether the estimator `name` reads a model file (learned, paper, paper-final, paper-seen, union,
/// known).
bool estimator_needs_model(const std::string& name);

/// A shared handle: copies share the loaded networks, so a policy holds one by value.
struct Estimators {
  struct Impl;
  std::string name = "prism";
  std::shared_ptr<const Impl> impl;

  /// `name` is one of estimator_names(); `model_path` is needed where estimator_needs_model.
  /// `converged_step` > 0 turns on the shape refinement's convergence skipping (learned, paper).
  /// `catalogue`: the meshes "known" fits (object frames; empty = the YCB-like catalogue).
  static Estimators make(const std::string& name, const std::string& model_path, float converged_step = 0.0f,
                         std::vector<clutterest::TriangleMesh> catalogue = {});
};

/// The chosen scale estimator; with `cache`, an unchanged partial cloud keeps its estimate.
struct AnyScale {
  Estimators est;  ///< a copy of the handle (no estimator set until assigned)
  std::shared_ptr<EstimateCache> cache;
  clutterest::ScaleEstimate estimate(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                     std::uint64_t seed) const;
};

/// The chosen shape estimator; with `cache`, an unchanged partial cloud keeps its estimate.
struct AnyShape {
  Estimators est;  ///< a copy of the handle (no estimator set until assigned)
  std::shared_ptr<EstimateCache> cache;
  clutterest::ShapeEstimate estimate(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                     const clutterest::ScaleEstimate& s, std::uint64_t seed) const;
  /// With the view the partial cloud came from ("known" judges its fits by the free-space rule;
  /// the others ignore it). A cached estimate is returned for an unchanged partial cloud even
  /// when the rest of the view changed.
  clutterest::ShapeEstimate estimate(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                     const clutterest::ScaleEstimate& s, std::uint64_t seed,
                                     const clutterest::Observation& view) const;

 private:
  clutterest::ShapeEstimate estimate(const clutterest::Cloud& p, const clutterest::ObjectFrame& f,
                                     const clutterest::ScaleEstimate& s, std::uint64_t seed,
                                     const clutterest::Observation* view) const;
};

}  // namespace clutterest_app
