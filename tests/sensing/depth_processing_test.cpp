#include "clutterest/sensing/depth_processing.hpp"

#include <catch2/catch.hpp>

#include "clutterest/core/error.hpp"

using namespace clutterest;

TEST_CASE("DepthProcessing: the programs' rule for filter and completion", "[sensing]") {
  CHECK(DepthProcessing::for_sensor(false, -1, false).empty());  // exact depth: nothing
  const DepthProcessing noisy = DepthProcessing::for_sensor(true, -1, false);
  REQUIRE(noisy.filter);
  CHECK(noisy.filter->radius == 4);
  CHECK_FALSE(noisy.completion);
  CHECK_FALSE(DepthProcessing::for_sensor(true, 0, false).filter);  // 0 = off
  const DepthProcessing given = DepthProcessing::for_sensor(true, -1, true);
  REQUIRE(given.completion);
  CHECK(given.completion->band == 0);  // given masks already cover the lost pixels
  const DepthProcessing segmented = DepthProcessing::for_sensor(true, -1, true, true);
  CHECK(segmented.completion->band == 1);  // segmented masks leave them outside
  CHECK_THROWS_AS(DepthProcessing::for_sensor(true, 33, false), Error);
}

TEST_CASE("DepthProcessing::apply completes, then smooths, inside the frame's own mask", "[sensing]") {
  Observation obs;
  obs.depth = DepthImage(20, 20, 0.0f);
  obs.mask = InstanceMask(20, 20, 2);
  for (int v = 0; v < 20; ++v)
    for (int u = 0; u < 20; ++u) obs.depth(u, v) = 0.9f + ((u + v) % 2 ? 0.002f : -0.002f);
  obs.depth(10, 10) = 0.0f;  // lost
  const DepthProcessing p = DepthProcessing::for_sensor(true, 2, true);
  DepthImage expected = obs.depth;
  InstanceMask m = obs.mask;
  DepthCompletionStats st;
  (*p.completion)(expected, m, &st);
  REQUIRE(st.filled == 1);
  expected = (*p.filter)(expected, m);
  DepthCompletionStats seen;
  p.apply(obs, &seen);
  CHECK(obs.depth.data == expected.data);
  CHECK(seen.filled == 1);
  CHECK(obs.depth(10, 10) == Approx(0.9f).margin(0.002f));
}
