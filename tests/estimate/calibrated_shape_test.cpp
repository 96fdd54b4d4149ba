#include "clutterest/estimate/calibrated_shape.hpp"

#include <catch2/catch.hpp>

#include <limits>

#include "clutterest/core/random.hpp"
#include "clutterest/estimate/passthrough.hpp"
#include "clutterest/geometry/object_frame.hpp"

using namespace clutterest;

namespace {
// 2 x 3 bins: u in [0, 0.2), [0.2, 1]; d in [0, 1 mm), [1 mm, 1 cm), [1 cm, inf).
PointCalibration small_table() {
  PointCalibration c;
  c.u_edges = {0.0f, 0.2f};
  c.d_edges = {0.0f, 0.001f, 0.01f};
  c.value = {0.0f, 0.1f, 0.4f,  //
             0.0f, 0.5f, 0.9f};
  return c;
}

// The partial cloud (U_shape 0.1), then each of its points raised by 5 mm and by 2 cm (U_shape 0.6).
struct RaisedCopies {
  ShapeEstimate estimate(const Cloud& partial, const ObjectFrame&, const ScaleEstimate&, std::uint64_t) const {
    const Eigen::Index n = partial.cols();
    ShapeEstimate s;
    s.points.resize(3, 3 * n);
    s.uncertainty.resize(3 * n);
    s.points.leftCols(n) = partial;
    s.points.middleCols(n, n) = partial.colwise() + Vec3(0.0f, 0.0f, 0.005f);
    s.points.rightCols(n) = partial.colwise() + Vec3(0.0f, 0.0f, 0.02f);
    s.uncertainty.head(n).setConstant(0.1f);
    s.uncertainty.tail(2 * n).setConstant(0.6f);
    return s;
  }
};

// The bin of x among lower edges e (the last one open above), by a plain scan.
int scan_bin(const std::vector<float>& e, float x) {
  int b = 0;
  for (std::size_t i = 0; i < e.size(); ++i)
    if (x >= e[i]) b = static_cast<int>(i);
  return b;
}
}  // namespace

TEST_CASE("point calibration: a value per bin of U_shape and distance - edges belong to the bin above",
          "[calibrated]") {
  const PointCalibration c = small_table();
  REQUIRE_NOTHROW(c.validate());
  CHECK(c(0.0f, 0.0f) == 0.0f);
  CHECK(c(0.1f, 0.0005f) == 0.0f);
  CHECK(c(0.1f, 0.001f) == 0.1f);  // on an edge: the bin above
  CHECK(c(0.1f, 0.0099f) == 0.1f);
  CHECK(c(0.1f, 0.01f) == 0.4f);
  CHECK(c(0.1f, 5.0f) == 0.4f);  // the last bin is open above
  CHECK(c(0.2f, 0.002f) == 0.5f);
  CHECK(c(1.0f, 0.02f) == 0.9f);
  CHECK(c(0.999f, 0.0f) == 0.0f);
}

TEST_CASE("point calibration rejects tables that do not fit their edges", "[calibrated]") {
  PointCalibration c = small_table();
  c.value.pop_back();
  CHECK_THROWS_AS(c.validate(), Error);
  c = small_table();
  c.u_edges = {0.1f, 0.2f};  // must start at 0
  CHECK_THROWS_AS(c.validate(), Error);
  c = small_table();
  c.d_edges = {0.0f, 0.01f, 0.01f};  // must ascend strictly
  CHECK_THROWS_AS(c.validate(), Error);
  c = small_table();
  c.value[2] = 1.5f;
  CHECK_THROWS_AS(c.validate(), Error);
  c = small_table();
  c.value[2] = 1.5f;
  CHECK_THROWS_AS((CalibratedShapeEstimator<PassthroughShape>(PassthroughShape{}, c)), Error);
  // A table broken after construction, and a non-finite U_shape from the inner estimator, are refused.
  Cloud partial(3, 4);
  partial << 0.0f, 0.01f, 0.0f, 0.01f, 0.0f, 0.0f, 0.01f, 0.01f, 0.05f, 0.05f, 0.05f, 0.05f;
  const ObjectFrame frame = object_frame(partial);
  CalibratedShapeEstimator<PassthroughShape> est(PassthroughShape{}, small_table());
  REQUIRE_NOTHROW(est.estimate(partial, frame, ScaleEstimate{}, 1));
  est.calibration.value.pop_back();
  CHECK_THROWS_WITH(est.estimate(partial, frame, ScaleEstimate{}, 1), Catch::Contains("values for"));
  struct NanShape {  // an estimator that breaks its contract
    ShapeEstimate estimate(const Cloud& p, const ObjectFrame&, const ScaleEstimate&, std::uint64_t) const {
      ShapeEstimate s;
      s.points = p;
      s.uncertainty = Scalars::Constant(p.cols(), std::numeric_limits<float>::quiet_NaN());
      return s;
    }
  };
  const CalibratedShapeEstimator<NanShape> nan(NanShape{}, small_table());
  CHECK_THROWS_WITH(nan.estimate(partial, frame, ScaleEstimate{}, 1), Catch::Contains("non-finite U_shape"));
}

TEST_CASE("calibrated estimator: each point's U_shape is the table's at its brute-force nearest observed point",
          "[calibrated]") {
  Rng rng(5);
  Cloud partial(3, 60);
  for (Eigen::Index i = 0; i < partial.cols(); ++i)  // a noisy top around (0.1, 0, 0.05)
    partial.col(i) =
        Vec3(0.1f + static_cast<float>(rng.uniform(-0.03, 0.03)), static_cast<float>(rng.uniform(-0.01, 0.01)), 0.05f);
  const RaisedCopies inner;
  const ObjectFrame frame = object_frame(partial);
  ScaleEstimate scale;
  const ShapeEstimate raw = inner.estimate(partial, frame, scale, 1);
  const PointCalibration table = small_table();
  const CalibratedShapeEstimator<RaisedCopies> cal(inner, table);
  const ShapeEstimate s = cal.estimate(partial, frame, scale, 1);
  REQUIRE(s.points.cols() == raw.points.cols());
  CHECK((s.points.array() == raw.points.array()).all());  // the points stay as they were
  int seen_bins[2][3] = {};
  for (Eigen::Index i = 0; i < s.points.cols(); ++i) {
    float d = std::numeric_limits<float>::infinity();
    for (Eigen::Index j = 0; j < partial.cols(); ++j) d = std::min(d, (partial.col(j) - s.points.col(i)).norm());
    const int ub = scan_bin(table.u_edges, raw.uncertainty[i]), db = scan_bin(table.d_edges, d);
    ++seen_bins[ub][db];
    INFO("point " << i << " d " << d);
    CHECK(s.uncertainty[i] == table.value[static_cast<std::size_t>(ub * 3 + db)]);
  }
  CHECK(seen_bins[0][0] == 60);  // the observed points: distance 0
  CHECK(seen_bins[1][1] == 60);  // 5 mm above the view (its plane is the nearest)
  CHECK(seen_bins[1][2] == 60);  // 2 cm above
  CHECK(s.uncertainty[0] == 0.0f);
  CHECK(s.uncertainty[60] == 0.5f);
  CHECK(s.uncertainty[120] == 0.9f);
}
