#include "clutterest/estimate/calibrated_scale.hpp"

#include <catch2/catch.hpp>

#include <limits>

#include "clutterest/geometry/object_frame.hpp"

using namespace clutterest;

namespace {
// u in [0, 0.001), [0.001, 0.05), [0.05, 1].
ScaleCalibration three_bins() {
  ScaleCalibration c;
  c.u_edges = {0.0f, 0.001f, 0.05f};
  c.value = {0.1f, 0.6f, 0.9f};
  return c;
}

// Returns fixed factors and a U_scale that a test sets.
struct FixedScale {
  float u = 0.0f;
  ScaleEstimate estimate(const Cloud&, const ObjectFrame&, std::uint64_t) const {
    ScaleEstimate s;
    s.factors = Vec3(0.5f, 0.6f, 0.7f);
    s.uncertainty = u;
    return s;
  }
};
static_assert(ScaleEstimatorLike<CalibratedScaleEstimator<FixedScale>>);
}  // namespace

TEST_CASE("scale calibration: a value per bin of U_scale - edges belong to the bin above - empty keeps it",
          "[calibrated]") {
  const ScaleCalibration c = three_bins();
  REQUIRE_NOTHROW(c.validate());
  CHECK(c(0.0f) == 0.1f);
  CHECK(c(0.0009f) == 0.1f);
  CHECK(c(0.001f) == 0.6f);  // on an edge: the bin above
  CHECK(c(0.049f) == 0.6f);
  CHECK(c(0.05f) == 0.9f);
  CHECK(c(1.0f) == 0.9f);  // the last bin is open above
  const ScaleCalibration none;
  REQUIRE_NOTHROW(none.validate());
  for (float u : {0.0f, 0.003f, 0.5f, 1.0f}) CHECK(none(u) == u);
}

TEST_CASE("scale calibration: bad tables are refused with what is wrong", "[calibrated]") {
  ScaleCalibration c = three_bins();
  c.u_edges[0] = 0.01f;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("start at 0"));
  c = three_bins();
  c.u_edges[2] = 0.001f;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("ascend"));
  c = three_bins();
  c.u_edges[2] = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("ascend"));
  c = three_bins();
  c.value.pop_back();
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("2 values for 3 bins"));
  c = three_bins();
  c.value[1] = 1.5f;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("[0, 1]"));
  CHECK_THROWS_WITH(CalibratedScaleEstimator<FixedScale>(FixedScale{}, c), Catch::Contains("[0, 1]"));
}

TEST_CASE("calibrated scale estimator: the factors unchanged - U_scale from the table", "[calibrated]") {
  Cloud partial(3, 4);
  partial << 0, 0.01f, 0, 0.01f, 0, 0, 0.01f, 0.01f, 0.02f, 0.02f, 0.02f, 0.02f;
  const ObjectFrame frame = object_frame(partial);
  for (const auto& [raw, want] : {std::pair{0.0f, 0.1f}, {0.0005f, 0.1f}, {0.02f, 0.6f}, {0.3f, 0.9f}}) {
    const CalibratedScaleEstimator<FixedScale> e(FixedScale{raw}, three_bins());
    const ScaleEstimate s = e.estimate(partial, frame, 7);
    CHECK(s.factors == FixedScale{raw}.estimate(partial, frame, 7).factors);
    CHECK(s.uncertainty == want);
  }
  // A U_scale outside [0, 1] from the inner estimator is an error, not a table lookup.
  const CalibratedScaleEstimator<FixedScale> bad(FixedScale{1.5f}, three_bins());
  CHECK_THROWS_WITH(bad.estimate(partial, frame, 7), Catch::Contains("outside [0, 1]"));
  const CalibratedScaleEstimator<FixedScale> nan(FixedScale{std::numeric_limits<float>::quiet_NaN()}, three_bins());
  CHECK_THROWS_WITH(nan.estimate(partial, frame, 7), Catch::Contains("outside [0, 1]"));
}
