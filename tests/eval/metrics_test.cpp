#include <catch2/catch.hpp>

#include "clutterest/eval/metrics.hpp"

using namespace clutterest;

TEST_CASE("scale relative error is the mean per-axis relative error") {
  CHECK(scale_relative_error(Vec3(1, 2, 3), Vec3(1, 2, 3)) == 0.0);
  CHECK(scale_relative_error(Vec3(1.1f, 2, 2.7f), Vec3(1, 2, 3)) == Approx((0.1 + 0 + 0.1) / 3).epsilon(1e-5));
  CHECK_THROWS_AS(scale_relative_error(Vec3(1, 1, 1), Vec3(0, 1, 1)), Error);
}

TEST_CASE("better rate counts the objects whose distance dropped") {
  CHECK(better_rate({1.0, 2.0, 3.0, 4.0}, {0.5, 2.0, 3.5, 1.0}) == Approx(0.5));
  CHECK_THROWS_AS(better_rate({1.0}, {}), Error);
}

TEST_CASE("Chamfer statistics average overall and per category") {
  ChamferStats s;
  ChamferResult a, b, c;
  a.mean = 1.0;
  a.mean_squared = 2.0;
  b.mean = 3.0;
  b.mean_squared = 4.0;
  c.mean = 5.0;
  c.mean_squared = 6.0;
  s.add("box", a);
  s.add("box", b);
  s.add("fruit", c);
  CHECK(s.all.mean() == Approx(3.0));
  CHECK(s.all.mean_sq() == Approx(4.0));
  CHECK(s.per_category["box"].mean() == Approx(2.0));
  CHECK(s.per_category["fruit"].n == 1);
}
