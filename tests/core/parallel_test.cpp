#include "clutterest/core/parallel.hpp"

#include <catch2/catch.hpp>

#include "clutterest/core/random.hpp"

#include <numeric>
#include <stdexcept>
#include <vector>

namespace {
std::vector<double> work(int threads) {
  std::vector<double> out(257);
  clutterest::parallel_for(out.size(), threads, [&](std::size_t i) {
    clutterest::Rng rng(clutterest::derive_seed(11, i));
    double s = 0;
    for (int k = 0; k < 1000; ++k) s += rng.normal();
    out[i] = s;
  });
  return out;
}
}  // namespace

TEST_CASE("parallel_for visits every item once, results do not depend on threads", "[core]") {
  std::vector<int> visits(1000, 0);
  clutterest::parallel_for(visits.size(), 2, [&](std::size_t i) { visits[i]++; });
  CHECK(std::accumulate(visits.begin(), visits.end(), 0) == 1000);
  CHECK(*std::min_element(visits.begin(), visits.end()) == 1);
  const auto one = work(1);
  CHECK(one == work(2));
  CHECK(one == work(3));
  CHECK(one == work(0));
}

TEST_CASE("parallel_for rethrows an item's exception and rejects negative threads", "[core]") {
  auto f = [](std::size_t i) {
    if (i == 17) throw std::runtime_error("item 17");
  };
  CHECK_THROWS_WITH(clutterest::parallel_for(100, 2, f), "item 17");
  CHECK_THROWS_AS(clutterest::parallel_for(10, -1, [](std::size_t) {}), clutterest::Error);
}
