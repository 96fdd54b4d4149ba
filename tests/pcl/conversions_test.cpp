#include "clutterest/pcl/conversions.hpp"

#include <catch2/catch.hpp>

#include <limits>

using namespace clutterest;

TEST_CASE("pcl conversions: round trip and invalid points", "[pcl][conversions]") {
  Cloud c(3, 3);
  c << 0.1f, 0.2f, 0.3f,  //
      -1.0f, 2.0f, 3.5f,  //
      0.0f, 1e-3f, 7.0f;
  const auto p = to_pcl(c);
  REQUIRE(p->size() == 3);
  CHECK(p->width == 3);
  CHECK(p->height == 1);
  CHECK(p->is_dense);
  CHECK((*p)[1].x == 0.2f);
  CHECK((*p)[1].y == 2.0f);
  CHECK((*p)[2].z == 7.0f);
  CHECK(from_pcl(*p) == c);

  (*p)[1].y = std::numeric_limits<float>::quiet_NaN();
  CHECK(from_pcl(*p).cols() == 3);
  const Cloud valid = from_pcl(*p, true);
  REQUIRE(valid.cols() == 2);
  CHECK(valid.col(1) == c.col(2));
  CHECK(from_pcl(*to_pcl(Cloud(3, 0))).cols() == 0);
  CHECK_FALSE(to_pcl(from_pcl(*p))->is_dense);
}
