// Hostile and degenerate input at the estimators' entry points (issue: reliability): every case
// either gives a finite estimate or a clutterest::Error naming the problem; never a crash.
#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <vector>

#include "../../fuzz/fuzz_targets_core.hpp"

using namespace clutterest;

namespace {
struct Estimators {
  ScaleEstimator<> scale;
  ShapeEstimator<> shape;
  Estimators() : scale(HyperSource(fuzz::fuzz_network(3))), shape(HyperSource(fuzz::fuzz_network(3))) {
    scale.refiner.settings.proposals = 64;
    scale.refiner.settings.iterations = 3;
    shape.refiner.settings.proposals = 128;
    shape.refiner.settings.iterations = 3;
  }
  ShapeEstimate run(const Cloud& c, const ObjectFrame& f) const {
    const ScaleEstimate s = scale.estimate(c, f, 1);
    return shape.estimate(c, f, s, 2);
  }
};

Cloud grid_cloud(int n, float dz) {
  Cloud c(3, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) c.col(i * n + j) = Vec3(0.002f * i, 0.001f * j, 0.03f + dz * i * j);
  return c;
}

void check_valid(const ShapeEstimate& e) {
  REQUIRE(e.points.cols() > 0);
  CHECK(e.points.allFinite());
  REQUIRE(e.uncertainty.size() == e.points.cols());
  CHECK(e.uncertainty.minCoeff() >= 0.0f);
  CHECK(e.uncertainty.maxCoeff() <= 1.0f);
}
}  // namespace

TEST_CASE("estimators reject an empty cloud", "[reliability][estimate]") {
  const Estimators est;
  CHECK_THROWS_WITH(est.scale.estimate(Cloud(3, 0), ObjectFrame{}, 1), Catch::Contains("at least 1"));
  CHECK_THROWS_AS(object_frame(Cloud(3, 0)), Error);
}

TEST_CASE("estimators reject NaN and infinite coordinates", "[reliability][estimate]") {
  const Estimators est;
  Cloud c = grid_cloud(8, 0.0f);
  const ObjectFrame f = object_frame(c);
  c(2, 5) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_WITH(est.run(c, f), Catch::Contains("NaN"));
  c(2, 5) = -std::numeric_limits<float>::infinity();
  CHECK_THROWS_WITH(est.run(c, f), Catch::Contains("NaN or infinite"));
}

TEST_CASE("estimators reject coordinates far outside the workspace", "[reliability][estimate]") {
  const Estimators est;
  Cloud c = grid_cloud(8, 0.0f);
  c(0, 3) = 5.0e3f;
  CHECK_THROWS_WITH(est.run(c, object_frame(c)), Catch::Contains("beyond the"));
}

TEST_CASE("a single point, a collinear and a planar cloud give finite estimates", "[reliability][estimate]") {
  const Estimators est;
  Cloud one(3, 1);
  one << 0.1f, 0.2f, 0.05f;
  check_valid(est.run(one, object_frame(one)));
  Cloud line(3, 50);
  for (int i = 0; i < 50; ++i) line.col(i) = Vec3(0.001f * i, 0.002f * i, 0.02f);
  check_valid(est.run(line, object_frame(line)));
  const Cloud plane = grid_cloud(10, 0.0f);
  check_valid(est.run(plane, object_frame(plane)));
}

TEST_CASE("a cloud beyond the point cap is thinned deterministically", "[reliability][estimate]") {
  // 4x the cap: the estimator sees an even-stride subsample, so memory stays bounded and the
  // result equals the estimate of that subsample.
  const Eigen::Index n = 4 * kMaxEstimatorPoints;
  Cloud big(3, n);
  Rng rng(3);
  for (Eigen::Index i = 0; i < n; ++i)
    big.col(i) = Vec3(float(rng.uniform(-0.05, 0.05)), float(rng.uniform(-0.03, 0.03)), 0.04f);
  Cloud thin(3, kMaxEstimatorPoints);
  for (Eigen::Index i = 0; i < kMaxEstimatorPoints; ++i) thin.col(i) = big.col(4 * i);
  const ObjectFrame f = object_frame(big);
  const NormalizedObject a = normalize_object(big, f, {});
  const NormalizedObject b = normalize_object(thin, f, {});
  REQUIRE(a.normalized.cols() == kMaxEstimatorPoints);
  CHECK(a.normalized == b.normalized);
}

TEST_CASE("recorded estimator fuzz inputs are accepted or rejected cleanly", "[reliability][fuzz]") {
  namespace fs = std::filesystem;
  int replayed = 0;
  for (const char* sub : {"fuzz/corpus/shape_estimator", "fuzz/regressions/shape_estimator"}) {
    const fs::path dir = fs::path(CLUTTEREST_SOURCE_DIR) / sub;
    if (!fs::exists(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      std::ifstream in(entry.path(), std::ios::binary);
      const std::vector<std::uint8_t> data{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
      INFO(entry.path().string());
      CHECK(fuzz::shape_estimation(data.data(), data.size()) == 0);
      ++replayed;
    }
  }
  CHECK(replayed >= 4);
}
