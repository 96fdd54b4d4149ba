#include "clutterest/estimate/shape_estimator.hpp"

#include <catch2/catch.hpp>

#include "clutterest/implicit/analytic.hpp"

using namespace clutterest;

using AnalyticShape = ShapeEstimator<FixedSource<SphereImplicit>>;
static_assert(ShapeEstimatorLike<AnalyticShape>);
static_assert(ShapeEstimatorLike<ShapeEstimator<>>);

TEST_CASE("shape estimator un-scales, completes, re-scales and returns to the world frame", "[estimate]") {
  // A unit-ish sphere in un-scaled units becomes an ellipsoid with semi-axes 0.4 * alpha * scale
  // around the normalisation centre, in the object frame, then the world.
  AnalyticShape est{FixedSource<SphereImplicit>{SphereImplicit{{Vec3::Zero(), 0.4f}, 0.01f}}};
  est.refiner.settings.proposals = 3000;
  est.refiner.settings.iterations = 60;
  est.refiner.settings.max_uncertainty = 0.01f;
  est.refiner.optimizer.settings.lr = 0.02f;
  Cloud partial(3, 5);
  partial << 0.30f, 0.40f, 0.30f, 0.40f, 0.35f,  //
      0.20f, 0.20f, 0.26f, 0.26f, 0.23f,         //
      0.08f, 0.08f, 0.08f, 0.08f, 0.08f;
  const ObjectFrame frame = object_frame(partial);
  ScaleEstimate scale;
  scale.factors = Vec3(1.0f, 0.6f, 0.8f);
  const ShapeEstimate e = est.estimate(partial, frame, scale, 5);
  REQUIRE(e.points.cols() > 500);
  REQUIRE(e.uncertainty.size() == e.points.cols());
  const nn::Normalization n = nn::compute_normalization(transform(frame.to_object(), partial), -frame.centroid.z());
  const Cloud obj = transform(frame.to_object(), e.points);
  for (Eigen::Index i = 0; i < obj.cols(); ++i) {
    const Vec3 u = ((obj.col(i) - n.center) / n.scale).cwiseQuotient(scale.factors);
    CHECK(std::abs(u.norm() - 0.4f) < 1.5e-3f);
  }
  CHECK((e.uncertainty.array() < 0.01f).all());
}

TEST_CASE("shape estimator falls back to the partial cloud when nothing is accepted", "[estimate]") {
  AnalyticShape est{FixedSource<SphereImplicit>{SphereImplicit{{Vec3::Constant(5.0f), 0.1f}, 0.01f}}};
  est.refiner.settings.proposals = 100;
  Cloud partial = Cloud::Random(3, 10);
  const ShapeEstimate e = est.estimate(partial, object_frame(partial), ScaleEstimate{}, 1);
  CHECK(e.points == partial);
  CHECK((e.uncertainty.array() == 1.0f).all());
  est.settings.fallback_to_partial = false;
  CHECK(est.estimate(partial, object_frame(partial), ScaleEstimate{}, 1).points.cols() == 0);
  ScaleEstimate bad;
  bad.factors.x() = 0.0f;
  CHECK_THROWS_AS(est.estimate(partial, object_frame(partial), bad, 1), Error);
}
