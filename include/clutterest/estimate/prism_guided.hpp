#pragma once
// Prism-guided scale and shape estimators: the learned estimators use what the extruded prism
// of a top-down view knows (geometry/prism.hpp: the mask footprint, the table, the visible
// height) instead of rediscovering it (docs/training.md).
//   input     the prism points of the partial cloud (normalised; un-scaled for shape) with a
//             4th channel, 1 on the visible top and 0 on the inferred walls and bottom
//             (estimate/network_input.hpp; the trainer builds exactly this);
//   scale     proposals start at the prism's extents (log-normal spread), are refined on the
//             scale field g(alpha) (Eq. 3-5); best proposal and U_scale = 1 - g (Eq. 4, 6);
//   shape     proposals start on the prism surface (plus optional Gaussian ones), are refined on
//             the shape field with Adam and clamped to the trained volume; accepted when
//             1 - g < 0.2 (over the final proposals or every iterate) or, relative, when among
//             the most confident; if too few are accepted, the prism itself is returned
//             (ShapeEstimate::fallback says so).
// The same classes run with the analytic PrismImplicit (PrismSource): the classical estimator,
// and the fallback when no model is given.

#include "clutterest/nn/layers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/estimate/estimate.hpp"
#include "clutterest/estimate/network_input.hpp"
#include "clutterest/geometry/voxel_filter.hpp"
#include "clutterest/implicit/hyper_implicit.hpp"
#include "clutterest/implicit/implicit.hpp"
#include "clutterest/implicit/prism_implicit.hpp"
#include "clutterest/refine/optimizers.hpp"
#include "clutterest/refine/proposal_refiner.hpp"
#include "clutterest/refine/sampler.hpp"

namespace clutterest {

/// The analytic prism field as an ImplicitSource: built from the (4-channel) prism input
/// itself. Bottom points are those at the table (lowest z of the input); wall confidence falls
/// linearly from the rim to the table.
struct PrismSource {
  PrismImplicitSettings settings;
  /// The field's sigma is in the estimator's units (un-scaled, about a unit cube).
  PrismSource() { settings.sigma = 0.02f; }
  int input_channels() const { return 4; }
  PrismImplicit implicit_for(const nn::Matrix& input) const {
    CLUTTEREST_CHECK(input.rows() == 4 && input.cols() > 0, "PrismSource: input must be 4 x N, N > 0");
    const Cloud p = input.topRows(3);
    const float zmin = p.row(2).minCoeff(), zmax = p.row(2).maxCoeff();
    const float span = std::max(zmax - zmin, 1e-6f);
    Scalars c(p.cols());
    for (Eigen::Index i = 0; i < p.cols(); ++i) {
      if (input(3, i) > 0.5f) {
        c[i] = settings.top_confidence;
      } else if (p(2, i) <= zmin + 1e-3f * span) {
        c[i] = settings.bottom_confidence;
      } else {
        const float f = std::clamp((zmax - p(2, i)) / span, 0.0f, 1.0f);
        c[i] = (1.0f - f) * settings.wall_rim_confidence + f * settings.wall_table_confidence;
      }
    }
    return PrismImplicit(p, c, settings);
  }
};

/// Scale factors of the prism: its full extents in the object frame / normalisation scale.
inline Vec3 prism_scale_factors(const NormalizedPrism& np) {
  return (np.points.rowwise().maxCoeff() - np.points.rowwise().minCoeff()).cwiseMax(1e-3f);
}

/// Scale estimator from the prism alone (the classical baseline): factors = the prism's extents,
/// U_scale = a fixed setting (a top-down view cannot tell how much is hidden).
class PrismScaleEstimator {
 public:
  struct Settings {
    PrismInputSettings input;
    float uncertainty = 0.3f;
  };
  Settings settings;

  ScaleEstimate estimate(const Cloud& partial_world, const ObjectFrame& frame, std::uint64_t) const {
    const NormalizedPrism np = normalized_prism(partial_world, frame, settings.input);
    ScaleEstimate e;
    e.factors = prism_scale_factors(np);
    e.uncertainty = std::clamp(settings.uncertainty, 0.0f, 1.0f);
    return e;
  }
};

template <ImplicitSource Source = HyperSource, ProposalOptimizer Optimizer = AdamOptimizer>
class PrismGuidedScaleEstimator {
 public:
  using Implicit = source_implicit_t<Source>;
  using Refiner = ProposalRefiner<Implicit, Optimizer, GaussianSampler>;

  struct Settings {
    PrismInputSettings input;
    Eigen::Index proposals = 512;
    float log_sigma = 0.15f;  ///< proposals = prism factors * exp(N(0, log_sigma^2)) per axis
    /// The paper's start instead (paper_scale_estimator): proposals ~ N(gaussian_mean,
    /// gaussian_sigma^2) per axis, ignoring the prism's extents.
    bool gaussian_start = false;
    float gaussian_mean = 0.8f;
    float gaussian_sigma = 0.3f;
  };
  Source source;
  Settings settings;
  Refiner refiner = default_refiner();

  PrismGuidedScaleEstimator() = default;
  explicit PrismGuidedScaleEstimator(Source s) : source(std::move(s)) {}

  /// Scale-factor refinement: clamped to [0.05, 1.6]^3, 20 Adam iterations, lr 0.02.
  static Refiner default_refiner() {
    Refiner r;
    r.settings.box_min = Vec3::Constant(0.05f);
    r.settings.box_max = Vec3::Constant(1.6f);
    r.settings.max_uncertainty = 1.0f;
    set_learning_rate(r.optimizer, 0.02f);
    return r;
  }

  ScaleEstimate estimate(const Cloud& partial_world, const ObjectFrame& frame, std::uint64_t seed) const {
    CLUTTEREST_CHECK(settings.proposals >= 1 && settings.log_sigma >= 0.0f,
                     "PrismGuidedScaleEstimator: need proposals >= 1 and log_sigma >= 0");
    const NormalizedPrism np = normalized_prism(partial_world, frame, settings.input);
    const auto pick =
        draw_prism_points(np.visible, settings.input.top_points, settings.input.inferred_points, derive_seed(seed, 1));
    const Implicit f = source.implicit_for(prism_network_input(np.points, np.visible, pick));
    const Vec3 prior = prism_scale_factors(np);
    Cloud x(3, settings.proposals);
    Rng rng(derive_seed(seed, 2));
    if (settings.gaussian_start) {  // Eq. (3): alpha_i ~ Gaussian
      CLUTTEREST_CHECK(settings.gaussian_sigma >= 0.0f && std::isfinite(settings.gaussian_mean),
                       "PrismGuidedScaleEstimator: gaussian_sigma must be >= 0 and gaussian_mean finite");
      for (Eigen::Index i = 0; i < x.cols(); ++i)
        for (int k = 0; k < 3; ++k)
          x(k, i) = static_cast<float>(rng.normal(settings.gaussian_mean, settings.gaussian_sigma));
    } else {
      x.col(0) = prior;
      for (Eigen::Index i = 1; i < x.cols(); ++i)
        for (int k = 0; k < 3; ++k)
          x(k, i) = prior[k] * static_cast<float>(std::exp(rng.normal(0.0, settings.log_sigma)));
    }
    const RefineResult r = refiner.refine_from(f, std::move(x));
    Eigen::Index best = 0;  // Eq. (6)
    for (Eigen::Index i = 1; i < r.confidence.size(); ++i)
      if (r.confidence[i] > r.confidence[best]) best = i;
    ScaleEstimate e;
    e.factors = r.proposals.col(best);
    e.uncertainty = std::clamp(1.0f - r.confidence[best], 0.0f, 1.0f);  // Eq. (4)
    return e;
  }
};

template <ImplicitSource Source = HyperSource, ProposalOptimizer Optimizer = AdamOptimizer>
class PrismGuidedShapeEstimator {
 public:
  using Implicit = source_implicit_t<Source>;
  using Refiner = ProposalRefiner<Implicit, Optimizer, GaussianSampler>;

  struct Settings {
    PrismInputSettings input;
    Eigen::Index prism_proposals = 4096;  ///< drawn from the prism surface (with repeats)
    Eigen::Index gaussian_proposals = 0;  ///< ~ N(0, 0.3^2) in the un-scaled frame
    float jitter = 0.01f;                 ///< N(0, jitter^2) added to prism proposals
    bool input_all_points = false;        ///< feed every prism point (the analytic source)
    float max_uncertainty = 0.2f;         ///< accept a refined proposal when 1 - g < this
    /// > 0: accept instead the refined proposals whose confidence is within the top
    /// `keep_fraction` of this object's (a relative threshold for a weakly trained field).
    float keep_fraction = 0.9f;
    /// Also return the observed points themselves (U_shape 0): what the camera saw is kept as is.
    bool include_visible = true;
    Eigen::Index min_accepted = 64;  ///< fewer accepted: return the prism instead
    /// > 0: at most this many accepted points are returned (a seeded subsample; collecting every
    /// iterate can accept N x (iterations + 1) points).
    Eigen::Index max_points = 0;
    /// > 0: the cap keeps points spread over voxels of this size (un-scaled normalised units,
    /// stratified_subsample) instead of a uniform draw, which follows where the iterates crowd.
    float subsample_voxel = 0.0f;
    float fallback_uncertainty = 0.5f;  ///< U_shape of the fallback prism points
  };
  Source source;
  Settings settings;
  Refiner refiner = default_refiner();

  PrismGuidedShapeEstimator() = default;
  explicit PrismGuidedShapeEstimator(Source s) : source(std::move(s)) {}

  /// Shape refinement: clamped to [-0.6, 0.6]^3, 20 Adam iterations, lr 0.002 (acceptance is
  /// applied by the estimator, see Settings).
  static Refiner default_refiner() {
    Refiner r;
    set_learning_rate(r.optimizer, 0.002f);
    r.settings.max_uncertainty = 1.0f;
    return r;
  }

  /// The shape field of one view and the map between the world and its frame (un-scaled
  /// normalised units, q = normalise(to_object(p)) / alpha): what estimate() refines on,
  /// exposed so that the field can be measured against the truth (eval_shapes --calibration).
  struct Field {
    Implicit implicit;
    Cloud prism;  ///< the view's prism points in the field's frame
    Pose to_object = Pose::Identity();
    Pose to_world = Pose::Identity();  ///< the exact frame.to_world() (not to_object's inverse)
    nn::Normalization normalization;
    Vec3 factors = Vec3::Ones();
    Cloud to_field(const Cloud& world) const {
      const Cloud p = normalization.normalize(transform(to_object, world));
      return factors.cwiseInverse().asDiagonal() * p;
    }
    Cloud field_to_world(const Cloud& q) const {
      const Cloud rescaled = factors.asDiagonal() * q;
      return transform(to_world, normalization.denormalize(rescaled));
    }
  };

  Field field(const Cloud& partial_world, const ObjectFrame& frame, const ScaleEstimate& scale,
              std::uint64_t seed) const {
    CLUTTEREST_CHECK(scale.factors.allFinite() && (scale.factors.array() > 0.0f).all(),
                     "PrismGuidedShapeEstimator: scale factors must be positive and finite");
    const NormalizedPrism np = normalized_prism(partial_world, frame, settings.input);
    const Vec3 inv = scale.factors.cwiseInverse();
    Cloud q = inv.asDiagonal() * np.points;
    std::vector<Eigen::Index> pick;
    if (settings.input_all_points) {
      pick.resize(static_cast<std::size_t>(q.cols()));
      for (Eigen::Index i = 0; i < q.cols(); ++i) pick[static_cast<std::size_t>(i)] = i;
    } else {
      pick = draw_prism_points(np.visible, settings.input.top_points, settings.input.inferred_points,
                               derive_seed(seed, 1));
    }
    Implicit f = source.implicit_for(prism_network_input(q, np.visible, pick));
    return Field{std::move(f), std::move(q), frame.to_object(), frame.to_world(), np.object.normalization,
                 scale.factors};
  }

  ShapeEstimate estimate(const Cloud& partial_world, const ObjectFrame& frame, const ScaleEstimate& scale,
                         std::uint64_t seed) const {
    CLUTTEREST_CHECK(settings.prism_proposals + settings.gaussian_proposals > 0,
                     "PrismGuidedShapeEstimator: needs at least one proposal");
    CLUTTEREST_CHECK(settings.max_points >= 0, "PrismGuidedShapeEstimator: max_points must be >= 0 (0 = no cap)");
    CLUTTEREST_CHECK(settings.subsample_voxel >= 0.0f && std::isfinite(settings.subsample_voxel),
                     "PrismGuidedShapeEstimator: subsample_voxel must be >= 0 and finite");
    CLUTTEREST_CHECK(settings.keep_fraction <= 0.0f || refiner.settings.keep == Keep::final,
                     "PrismGuidedShapeEstimator: the relative acceptance (keep_fraction > 0) ranks the final "
                     "proposals; use the absolute acceptance with Keep::every_iteration");
    const Field field_ = field(partial_world, frame, scale, seed);
    const Implicit& f = field_.implicit;
    const Cloud& q = field_.prism;
    // Proposals: on the prism surface (jittered), then Gaussian ones.
    const Eigen::Index n = settings.prism_proposals + settings.gaussian_proposals;
    Cloud x(3, n);
    Rng rng(derive_seed(seed, 2));
    for (Eigen::Index i = 0; i < settings.prism_proposals; ++i) {
      const Eigen::Index j = static_cast<Eigen::Index>(rng.below(static_cast<std::uint64_t>(q.cols())));
      for (int k = 0; k < 3; ++k) x(k, i) = q(k, j) + static_cast<float>(rng.normal(0.0, settings.jitter));
    }
    for (Eigen::Index i = settings.prism_proposals; i < n; ++i)
      for (int k = 0; k < 3; ++k) x(k, i) = static_cast<float>(rng.normal(0.0, 0.3));
    ShapeEstimate e;
    Cloud local;
    if (settings.keep_fraction > 0.0f) {
      // Relative acceptance: the final proposals within the top keep_fraction of confidence.
      const RefineResult r = refiner.refine_from(f, std::move(x));
      e.proposal_iterations = r.proposal_iterations;
      float threshold = 1.0f;
      if (r.confidence.size() > 0) {
        std::vector<float> c(r.confidence.data(), r.confidence.data() + r.confidence.size());
        const std::size_t k = std::min(
            c.size() - 1, static_cast<std::size_t>((1.0f - std::min(settings.keep_fraction, 1.0f)) * c.size()));
        std::nth_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(k), c.end());
        threshold = c[k];
      }
      for (Eigen::Index i = 0; i < r.confidence.size(); ++i) e.accepted += r.confidence[i] >= threshold;
      local.resize(3, e.accepted);
      e.uncertainty.resize(e.accepted);
      Eigen::Index j = 0;
      for (Eigen::Index i = 0; i < r.confidence.size(); ++i) {
        if (r.confidence[i] < threshold) continue;
        local.col(j) = r.proposals.col(i);
        e.uncertainty[j++] = std::clamp(1.0f - r.confidence[i], 0.0f, 1.0f);
      }
    } else {
      // Absolute acceptance, 1 - g < max_uncertainty (Eq. 5's refinement, the paper's rule), over
      // the final proposals or over every iterate (the refiner's Keep).
      auto absolute = refiner;
      absolute.settings.max_uncertainty = settings.max_uncertainty;
      RefineResult r = absolute.refine_from(f, std::move(x));
      e.proposal_iterations = r.proposal_iterations;
      e.accepted = r.points.cols();
      local = std::move(r.points);
      e.uncertainty = std::move(r.uncertainty);
    }
    if (e.accepted >= settings.min_accepted) {
      if (settings.max_points > 0 && local.cols() > settings.max_points) {
        if (settings.subsample_voxel > 0.0f) {  // spread over voxels
          const std::vector<Eigen::Index> keep =
              stratified_subsample(local, settings.max_points, settings.subsample_voxel, derive_seed(seed, 4));
          Cloud p(3, settings.max_points);
          Scalars u(settings.max_points);
          for (Eigen::Index i = 0; i < settings.max_points; ++i) {
            p.col(i) = local.col(keep[static_cast<std::size_t>(i)]);
            u[i] = e.uncertainty[keep[static_cast<std::size_t>(i)]];
          }
          local = std::move(p);
          e.uncertainty = std::move(u);
        } else {  // a seeded uniform draw
          Rng pick(derive_seed(seed, 4));
          for (Eigen::Index i = 0; i < settings.max_points; ++i) {
            const Eigen::Index j =
                i + static_cast<Eigen::Index>(pick.below(static_cast<std::uint64_t>(local.cols() - i)));
            local.col(i).swap(local.col(j));
            std::swap(e.uncertainty[i], e.uncertainty[j]);
          }
          local.conservativeResize(3, settings.max_points);
          e.uncertainty.conservativeResize(settings.max_points);
        }
      }
    } else {  // the field accepted (almost) nothing: the prism, marked uncertain
      local = q;
      e.uncertainty = Scalars::Constant(q.cols(), settings.fallback_uncertainty);
      e.fallback = true;
    }
    e.points = field_.field_to_world(local);
    if (settings.include_visible) {
      const Eigen::Index m = e.points.cols();
      e.points.conservativeResize(3, m + partial_world.cols());
      e.points.rightCols(partial_world.cols()) = partial_world;
      e.uncertainty.conservativeResize(m + partial_world.cols());
      e.uncertainty.tail(partial_world.cols()).setZero();
    }
    return e;
  }
};

/// The classical estimators: the analytic prism field, every prism point as input.
using PrismShapeEstimator = PrismGuidedShapeEstimator<PrismSource>;
/// Absolute acceptance (every prism point has U <= 0.15 < 0.2) and a larger step (lr 0.005):
/// the analytic field is exact, proposals only need to shed their jitter.
inline PrismShapeEstimator make_prism_shape_estimator() {
  PrismShapeEstimator e;
  e.settings.input_all_points = true;
  e.settings.keep_fraction = 0.0f;
  set_learning_rate(e.refiner.optimizer, 0.005f);
  return e;
}

/// Where the paper's text leaves the refinement open, the two readings (docs/training.md,
/// "The paper's refinement"): which iterates are candidates for acceptance.
struct PaperRefinement {
  /// every_iteration (default): a point is kept when 1 - g < 0.2 at any of the 21 iterates, the
  /// way HyperPCR collects its surface; final: only the proposals after the last step.
  Keep keep = Keep::every_iteration;
  float scale_lr = 0.1f;            ///< the paper's lr (its scale refinement states no other)
  Eigen::Index max_points = 16384;  ///< cap of the returned points (ours; 0 = none)
  /// Two additions of ours (the `paper-seen` estimator; off = the paper as stated): the observed
  /// points are returned too (U_shape 0), and the scale comes from the prism-guided estimator
  /// (proposals around the prism's extents) instead of N(0.8, 0.3^2) at scale_lr.
  bool add_observed = false;
  bool prism_scale = false;
  Eigen::Index proposals = 16384;  ///< Gaussian shape proposals (the paper's count)
};

/// The paper's configuration of the same networks (its Sec. III): scale proposals ~ N(0.8, 0.3^2)
/// per axis (no prism start; the refiner box [0.05, 1.6] as above) refined at lr 0.1, shape
/// proposals N(0, 0.3^2) in the un-scaled frame, Adam lr 0.1 for 20 iterations, a point kept
/// when 1 - g < 0.2, no observed points added. Where it departs from the paper: when fewer than
/// min_accepted proposals pass, the prism is returned (marked U = 0.5, ShapeEstimate::fallback)
/// rather than nothing; at most max_points accepted points are returned.
template <ImplicitSource Source>
PrismGuidedScaleEstimator<Source> paper_scale_estimator(Source s, const PaperRefinement& reading = {}) {
  CLUTTEREST_CHECK(reading.scale_lr > 0.0f && std::isfinite(reading.scale_lr),
                   "paper_scale_estimator: scale_lr must be positive");
  PrismGuidedScaleEstimator<Source> e(std::move(s));
  if (reading.prism_scale) return e;
  e.settings.gaussian_start = true;
  set_learning_rate(e.refiner.optimizer, reading.scale_lr);
  return e;
}
template <ImplicitSource Source, ProposalOptimizer Optimizer = AdamOptimizer>
PrismGuidedShapeEstimator<Source, Optimizer> paper_shape_estimator(Source s, const PaperRefinement& reading = {}) {
  CLUTTEREST_CHECK(reading.max_points >= 0, "paper_shape_estimator: max_points must be >= 0 (0 = no cap)");
  CLUTTEREST_CHECK(reading.proposals > 0, "paper_shape_estimator: proposals must be positive");
  PrismGuidedShapeEstimator<Source, Optimizer> e(std::move(s));
  e.settings.prism_proposals = 0;
  e.settings.gaussian_proposals = reading.proposals;
  e.settings.keep_fraction = 0.0f;
  e.settings.max_uncertainty = 0.2f;
  e.settings.include_visible = reading.add_observed;
  e.settings.max_points = reading.max_points;
  e.refiner.settings.keep = reading.keep;
  set_learning_rate(e.refiner.optimizer, 0.1f);
  return e;
}

static_assert(ScaleEstimatorLike<PrismScaleEstimator>);
static_assert(ScaleEstimatorLike<PrismGuidedScaleEstimator<>>);
static_assert(ShapeEstimatorLike<PrismGuidedShapeEstimator<>>);
static_assert(ShapeEstimatorLike<PrismShapeEstimator>);

}  // namespace clutterest
