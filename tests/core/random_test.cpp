#include "clutterest/core/random.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

using clutterest::Rng;

TEST_CASE("Rng: same seed, same stream, different seeds differ", "[core][random]") {
  Rng a(42), b(42), c(43);
  int differ = 0;
  for (int i = 0; i < 1000; ++i) {
    const auto x = a();
    REQUIRE(x == b());
    differ += (x != c());
  }
  CHECK(differ > 990);
}

TEST_CASE("Rng: uniform and normal moments match their distributions", "[core][random]") {
  Rng rng(1);
  const int n = 200000;
  double su = 0, suu = 0, sn = 0, snn = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    su += u;
    suu += u * u;
    const double z = rng.normal();
    sn += z;
    snn += z * z;
  }
  // Standard errors: uniform mean 0.00065, normal mean 0.0022, normal variance 0.0032.
  CHECK(std::abs(su / n - 0.5) < 0.003);
  CHECK(std::abs(suu / n - su * su / n / n - 1.0 / 12.0) < 0.002);
  CHECK(std::abs(sn / n) < 0.01);
  CHECK(std::abs(snn / n - 1.0) < 0.015);
}

TEST_CASE("Rng::below is uniform over its range", "[core][random]") {
  Rng rng(5);
  std::vector<int> counts(7, 0);
  const int n = 70000;
  for (int i = 0; i < n; ++i) counts[rng.below(7)]++;
  for (int c : counts) CHECK(std::abs(c - n / 7) < 400);  // ~4.4 sigma
}

TEST_CASE("derive_seed gives distinct child seeds", "[core][random]") {
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t i = 0; i < 1000; ++i) seeds.push_back(clutterest::derive_seed(9, i));
  std::sort(seeds.begin(), seeds.end());
  CHECK(std::adjacent_find(seeds.begin(), seeds.end()) == seeds.end());
  CHECK(clutterest::derive_seed(9, 3) == clutterest::derive_seed(9, 3));
  CHECK(clutterest::derive_seed(9, 3) != clutterest::derive_seed(10, 3));
}
