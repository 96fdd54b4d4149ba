#include "clutterest/estimate/union_shape.hpp"

#include <catch2/catch.hpp>

#include "clutterest/core/random.hpp"

using namespace clutterest;

namespace {

// A shape estimator that returns `n` points at x = tag, its seed in y, and U = u; it falls back
// when asked to.
struct Tagged {
  float tag = 0.0f, u = 0.0f;
  Eigen::Index n = 1;
  bool fallback = false;
  bool bad_sizes = false;
  ShapeEstimate estimate(const Cloud&, const ObjectFrame&, const ScaleEstimate& s, std::uint64_t seed) const {
    ShapeEstimate e;
    e.points = Cloud::Zero(3, n);
    e.points.row(0).setConstant(tag);
    e.points.row(1).setConstant(static_cast<float>(seed % 1000));
    e.points.row(2).setConstant(s.factors.x());
    e.uncertainty = Scalars::Constant(bad_sizes ? n + 1 : n, u);
    e.fallback = fallback;
    e.accepted = 10 * n;
    e.proposal_iterations = 100 * n;
    return e;
  }
};

}  // namespace

TEST_CASE("the union of two shape estimators: first's points then second's, each with its own U", "[union]") {
  const UnionShapeEstimator<Tagged, Tagged> est(Tagged{1.0f, 0.1f, 3}, Tagged{2.0f, 0.4f, 2});
  ScaleEstimate scale;
  scale.factors = Vec3(0.7f, 1.0f, 1.0f);
  const ShapeEstimate e = est.estimate(Cloud::Zero(3, 5), ObjectFrame{}, scale, 42);
  REQUIRE(e.points.cols() == 5);
  REQUIRE(e.uncertainty.size() == 5);
  for (int i = 0; i < 5; ++i) {
    CHECK(e.points(0, i) == (i < 3 ? 1.0f : 2.0f));
    CHECK(e.uncertainty[i] == Approx(i < 3 ? 0.1f : 0.4f));
    CHECK(e.points(2, i) == Approx(0.7f));  // both on the same scale
  }
  // Each part has its own seed, derived from the union's.
  CHECK(e.points(1, 0) == static_cast<float>(derive_seed(42, 1) % 1000));
  CHECK(e.points(1, 4) == static_cast<float>(derive_seed(42, 2) % 1000));
  CHECK(e.accepted == 50);
  CHECK(e.proposal_iterations == 500);
  CHECK(!e.fallback);
  // Same seed, same result.
  CHECK(est.estimate(Cloud::Zero(3, 5), ObjectFrame{}, scale, 42).points == e.points);
  // A floor on the second part's U leaves the first part's alone.
  UnionShapeEstimator<Tagged, Tagged> floored = est;
  floored.second_min_uncertainty = 0.5f;
  floored.second.u = 0.7f;  // above the floor: kept
  const ShapeEstimate g = floored.estimate(Cloud::Zero(3, 5), ObjectFrame{}, scale, 42);
  CHECK(g.points == e.points);
  floored.second.u = 0.4f;  // below: raised
  const ShapeEstimate h = floored.estimate(Cloud::Zero(3, 5), ObjectFrame{}, scale, 42);
  for (int i = 0; i < 5; ++i) {
    CHECK(g.uncertainty[i] == Approx(i < 3 ? 0.1f : 0.7f));
    CHECK(h.uncertainty[i] == Approx(i < 3 ? 0.1f : 0.5f));
  }
}

TEST_CASE("the union drops the second estimator's fallback and keeps the first's flag", "[union]") {
  ScaleEstimate scale;
  UnionShapeEstimator<Tagged, Tagged> est(Tagged{1.0f, 0.1f, 3}, Tagged{2.0f, 0.5f, 4, true});
  ShapeEstimate e = est.estimate(Cloud::Zero(3, 1), ObjectFrame{}, scale, 1);
  CHECK(e.points.cols() == 3);
  CHECK(!e.fallback);
  CHECK(e.accepted == 70);  // what the second accepted still counts
  est.drop_second_fallback = false;
  CHECK(est.estimate(Cloud::Zero(3, 1), ObjectFrame{}, scale, 1).points.cols() == 7);
  est.first.fallback = true;
  est.second.fallback = false;
  e = est.estimate(Cloud::Zero(3, 1), ObjectFrame{}, scale, 1);
  CHECK(e.points.cols() == 7);
  CHECK(e.fallback);
}

TEST_CASE("the union refuses a part whose points and uncertainties disagree", "[union]") {
  const UnionShapeEstimator<Tagged, Tagged> est(Tagged{1.0f, 0.1f, 3}, Tagged{2.0f, 0.4f, 2, false, true});
  CHECK_THROWS_WITH(est.estimate(Cloud::Zero(3, 1), ObjectFrame{}, ScaleEstimate{}, 1),
                    Catch::Contains("points and uncertainties of different sizes"));
}
