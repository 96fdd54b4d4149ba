#pragma once
// Registration policies (geometry/registration.hpp) through PCL: point-to-point ICP
// (pcl::IterativeClosestPoint) and Generalized ICP (pcl::GeneralizedIterativeClosestPoint).
// PCL adapter: link clutterest::pcl (which links PCL's registration component).
//
// Both run coarse to fine: one PCL alignment per entry of `max_correspondence_distances`, each
// starting from the previous result (the first from the guess), so a guess a few centimetres off
// still converges while the last stage only uses close pairs. `converged` is PCL's verdict for
// the last stage; `fitness` is PCL's getFitnessScore within the last stage's distance (m^2).
// Deterministic: exact kd-tree search (clutterest's, pcl/search.hpp), no random sampling.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_svd_scale.h>

#include <Eigen/SVD>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/geometry/registration.hpp"
#include "clutterest/pcl/conversions.hpp"
#include "clutterest/pcl/search.hpp"

namespace clutterest {

namespace detail {

inline void check_registration_input(const Cloud& source, const Cloud& target, const Pose& guess,
                                     const std::vector<float>& stages, const char* who) {
  check_cloud(source, std::string(who) + ": source", 3);
  check_cloud(target, std::string(who) + ": target", 3);
  CLUTTEREST_CHECK(guess.matrix().allFinite(), std::string(who) + ": initial guess is not finite");
  CLUTTEREST_CHECK(!stages.empty(), std::string(who) + ": needs at least one correspondence distance");
  for (float d : stages)
    CLUTTEREST_CHECK(d > 0.0f && std::isfinite(d), std::string(who) + ": correspondence distances must be positive");
}

struct NoInputHook {
  template <class R>
  void operator()(R&) const {}
};

/// Runs a configured PCL registration object through the stages; `after_inputs(reg)` runs once
/// the clouds are set (GICP: hand it the target's cached covariances).
template <class PclReg, class Hook = NoInputHook>
RegistrationResult run_stages(PclReg& reg, const Cloud& source, const Cloud& target, const Pose& guess,
                              const std::vector<float>& stages, Hook&& after_inputs = {}, bool similarity = false) {
  // Our kd-tree instead of FLANN's (pcl/search.hpp): same neighbours, no OpenMP region per query.
  reg.setSearchMethodSource(std::make_shared<PclNanoflannSearch>());
  reg.setSearchMethodTarget(std::make_shared<PclNanoflannSearch>());
  reg.setInputSource(to_pcl(source));
  reg.setInputTarget(to_pcl(target));
  after_inputs(reg);
  ::pcl::PointCloud<::pcl::PointXYZ> aligned;
  Eigen::Matrix4f t = guess.matrix();
  RegistrationResult r;
  for (float d : stages) {
    reg.setMaxCorrespondenceDistance(static_cast<double>(d));
    reg.align(aligned, t);
    t = reg.getFinalTransformation();
    r.converged = reg.hasConverged();
    if (!t.allFinite()) {
      r.converged = false;
      return r;
    }
  }
  r.fitness = reg.getFitnessScore(static_cast<double>(stages.back()) * static_cast<double>(stages.back()));
  // Re-orthonormalise: PCL's float SVD leaves ~1e-7 drift that Pose's inverse() assumes away.
  Pose p = Pose::Identity();
  const Eigen::JacobiSVD<Mat3> svd(t.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 rot = svd.matrixU() * svd.matrixV().transpose();
  if (similarity) r.scale = svd.singularValues().mean();  // s R: three equal singular values s
  if (rot.determinant() < 0.0f) {
    Mat3 u = svd.matrixU();
    u.col(2) *= -1.0f;
    rot = u * svd.matrixV().transpose();
  }
  p.linear() = rot;
  p.translation() = t.topRightCorner<3, 1>();
  r.transform = p;
  return r;
}

/// PCL's GICP with its covariance computation reachable (a protected member there).
struct PclGicp : ::pcl::GeneralizedIterativeClosestPoint<::pcl::PointXYZ, ::pcl::PointXYZ> {
  using Base = ::pcl::GeneralizedIterativeClosestPoint<::pcl::PointXYZ, ::pcl::PointXYZ>;
  MatricesVectorPtr covariances_of(const ::pcl::PointCloud<::pcl::PointXYZ>::ConstPtr& cloud) {
    auto tree = std::make_shared<PclNanoflannSearch>();
    tree->setInputCloud(cloud);
    auto out = std::make_shared<MatricesVector>();
    computeCovariances<::pcl::PointXYZ>(cloud, tree, *out);
    return out;
  }
};

/// GICP's per-point covariances by cloud (exact content match), so that aligning many views or
/// guesses to the same target, or one view from many guesses, computes them once. Bounded (oldest dropped first);
/// thread-safe; shared by the copies of a GicpRegistration.
class GicpCovarianceCache {
 public:
  using Covariances = PclGicp::MatricesVectorPtr;
  explicit GicpCovarianceCache(std::size_t capacity = 64) : capacity_(capacity) {}

  /// The covariances of `target` from the cache, or computed by `compute()` and stored.
  template <class Compute>
  Covariances get(const Cloud& target, int neighbors, Compute&& compute) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const Entry& e : entries_)
        if (e.neighbors == neighbors && e.cloud.cols() == target.cols() && e.cloud == target) return e.covariances;
    }
    Covariances c = compute();  // outside the lock: other threads keep working
    std::lock_guard<std::mutex> lock(mutex_);
    if (capacity_ == 0) return c;
    if (entries_.size() >= capacity_) entries_.erase(entries_.begin());
    entries_.push_back({target, neighbors, c});
    return c;
  }
  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return entries_.size();
  }

 private:
  struct Entry {
    Cloud cloud;
    int neighbors = 0;
    Covariances covariances;
  };
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
};

}  // namespace detail

/// Point-to-point ICP (pcl::IterativeClosestPoint, SVD transformation estimation).
struct IcpRegistration {
  struct Settings {
    std::vector<float> max_correspondence_distances = {0.02f, 0.008f, 0.004f};  ///< m, per stage
    int max_iterations = 50;                                                    ///< per stage
    double transformation_epsilon = 1e-10;                                      ///< squared change of the transform
    double euclidean_fitness_epsilon = 1e-10;  ///< change of the mean squared error, m^2
    bool reciprocal = false;                   ///< only mutual nearest neighbours
  };
  Settings settings;

  RegistrationResult align(const Cloud& source, const Cloud& target, const Pose& guess) const {
    detail::check_registration_input(source, target, guess, settings.max_correspondence_distances, "IcpRegistration");
    CLUTTEREST_CHECK(settings.max_iterations >= 1, "IcpRegistration: max_iterations must be >= 1");
    ::pcl::IterativeClosestPoint<::pcl::PointXYZ, ::pcl::PointXYZ> icp;
    icp.setMaximumIterations(settings.max_iterations);
    icp.setTransformationEpsilon(settings.transformation_epsilon);
    icp.setEuclideanFitnessEpsilon(settings.euclidean_fitness_epsilon);
    icp.setUseReciprocalCorrespondences(settings.reciprocal);
    return detail::run_stages(icp, source, target, guess, settings.max_correspondence_distances);
  }
};

/// Point-to-point ICP that also fits one scale of the source (pcl::IterativeClosestPoint with
/// pcl::registration::TransformationEstimationSVDScale, Umeyama's similarity): T * (scale *
/// source) ~ target. For clouds that cover the same surface: a partial view against a whole mesh
/// lets the scale drift (a patch fits inside any larger face), which is why the known-objects
/// estimator registers rigidly and judges the scale itself.
struct ScaledIcpRegistration {
  IcpRegistration::Settings settings;

  RegistrationResult align(const Cloud& source, const Cloud& target, const Pose& guess) const {
    detail::check_registration_input(source, target, guess, settings.max_correspondence_distances,
                                     "ScaledIcpRegistration");
    CLUTTEREST_CHECK(settings.max_iterations >= 1, "ScaledIcpRegistration: max_iterations must be >= 1");
    ::pcl::IterativeClosestPoint<::pcl::PointXYZ, ::pcl::PointXYZ> icp;
    icp.setTransformationEstimation(
        std::make_shared<::pcl::registration::TransformationEstimationSVDScale<::pcl::PointXYZ, ::pcl::PointXYZ>>());
    icp.setMaximumIterations(settings.max_iterations);
    icp.setTransformationEpsilon(settings.transformation_epsilon);
    icp.setEuclideanFitnessEpsilon(settings.euclidean_fitness_epsilon);
    icp.setUseReciprocalCorrespondences(settings.reciprocal);
    return detail::run_stages(icp, source, target, guess, settings.max_correspondence_distances, detail::NoInputHook{},
                              true);
  }
};

/// Generalized ICP (Segal et al. 2009; pcl::GeneralizedIterativeClosestPoint): plane-to-plane,
/// covariances from the `covariance_neighbors` nearest points of each cloud.
struct GicpRegistration {
  struct Settings {
    std::vector<float> max_correspondence_distances = {0.02f, 0.008f, 0.004f};  ///< m, per stage
    int max_iterations = 50;                                                    ///< per stage
    int covariance_neighbors = 20;                                              ///< k for the per-point covariances
    double transformation_epsilon = 1e-10;
    double rotation_epsilon = 1e-10;
    int max_optimizer_iterations = 20;  ///< BFGS iterations per ICP iteration
    /// BFGS stops when the cost gradient falls below these (PCL's defaults, 1e-2, stop at once
    /// in metres: the gradients of a millimetre misalignment are far smaller).
    double translation_gradient_tolerance = 1e-10;
    double rotation_gradient_tolerance = 1e-10;
  };
  Settings settings;
  /// Source and target covariances by cloud (copies share it; null: computed at every align()).
  std::shared_ptr<detail::GicpCovarianceCache> cache = std::make_shared<detail::GicpCovarianceCache>();

  RegistrationResult align(const Cloud& source, const Cloud& target, const Pose& guess) const {
    detail::check_registration_input(source, target, guess, settings.max_correspondence_distances, "GicpRegistration");
    CLUTTEREST_CHECK(
        settings.max_iterations >= 1 && settings.covariance_neighbors >= 3 && settings.max_optimizer_iterations >= 1,
        "GicpRegistration: need max_iterations >= 1, covariance_neighbors >= 3, "
        "max_optimizer_iterations >= 1");
    CLUTTEREST_CHECK(source.cols() >= settings.covariance_neighbors && target.cols() >= settings.covariance_neighbors,
                     "GicpRegistration: clouds need at least covariance_neighbors (" +
                         std::to_string(settings.covariance_neighbors) + ") points");
    detail::PclGicp gicp;
    gicp.setMaximumIterations(settings.max_iterations);
    gicp.setCorrespondenceRandomness(settings.covariance_neighbors);
    gicp.setTransformationEpsilon(settings.transformation_epsilon);
    gicp.setRotationEpsilon(settings.rotation_epsilon);
    gicp.setMaximumOptimizerIterations(settings.max_optimizer_iterations);
    gicp.setTranslationGradientTolerance(settings.translation_gradient_tolerance);
    gicp.setRotationGradientTolerance(settings.rotation_gradient_tolerance);
    if (!cache) return detail::run_stages(gicp, source, target, guess, settings.max_correspondence_distances);
    return detail::run_stages(
        gicp, source, target, guess, settings.max_correspondence_distances, [&](detail::PclGicp& g) {
          const int k = settings.covariance_neighbors;
          g.setTargetCovariances(cache->get(target, k, [&] { return g.covariances_of(g.getInputTarget()); }));
          g.setSourceCovariances(cache->get(source, k, [&] { return g.covariances_of(g.getInputSource()); }));
        });
  }
};

/// The registration the object memory uses with PCL: GICP (stages 2 cm, 6 mm), whose
/// plane-to-plane cost pins the rotation, then point-to-point ICP (4 mm), which pins the in-plane
/// translation that GICP lets slide on the flat faces of boxes (docs/memory.md: on the scripted
/// tracking sequence this pair stays within 1 mm / 0.8 degree where either alone does not).
using TrackingRegistration = ChainedRegistration<GicpRegistration, IcpRegistration>;

inline TrackingRegistration make_tracking_registration() {
  TrackingRegistration r;
  r.first.settings.max_correspondence_distances = {0.02f, 0.006f};
  r.first.settings.max_iterations = 30;
  r.first.settings.transformation_epsilon = 1e-8;
  r.first.settings.rotation_epsilon = 1e-8;
  r.second.settings.max_correspondence_distances = {0.004f};
  r.second.settings.max_iterations = 30;
  r.second.settings.transformation_epsilon = 1e-8;
  r.second.settings.euclidean_fitness_epsilon = 1e-8;
  return r;
}

/// The tracking chain cut short for pass 2's screening of yaw guesses (ObjectMemory::screening,
/// on a coarse view): one GICP stage at 2 cm, one ICP stage at 8 mm, 10 iterations each. Its
/// result is only judged by the loose screening check; accepted alignments come from
/// make_tracking_registration().
inline TrackingRegistration make_screening_registration() {
  TrackingRegistration r = make_tracking_registration();
  r.first.settings.max_correspondence_distances = {0.02f};
  r.first.settings.max_iterations = 10;
  r.second.settings.max_correspondence_distances = {0.008f};
  r.second.settings.max_iterations = 10;
  return r;
}

static_assert(Registration<IcpRegistration>);
static_assert(Registration<GicpRegistration>);
static_assert(Registration<TrackingRegistration>);

}  // namespace clutterest
