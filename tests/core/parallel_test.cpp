#include "clutterest/core/parallel.hpp"

#include <catch2/catch.hpp>

#include "clutterest/core/random.hpp"

#include <atomic>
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

TEST_CASE("ThreadPool runs every item once per run, over many runs", "[core]") {
  clutterest::ThreadPool pool(3);
  CHECK(pool.size() == 3);
  std::vector<int> visits(97, 0);
  for (int run = 0; run < 500; ++run) {
    const std::size_t n = 1 + static_cast<std::size_t>(run) % visits.size();
    pool.run(n, [&](std::size_t i) { visits[i]++; });
  }
  // item i is in the runs whose n exceeds i: run % 97 >= i, 500 runs
  for (std::size_t i = 0; i < visits.size(); ++i) {
    int want = 0;
    for (int run = 0; run < 500; ++run) want += static_cast<std::size_t>(run) % visits.size() >= i ? 1 : 0;
    REQUIRE(visits[i] == want);
  }
  std::vector<double> out(257);
  pool.run(out.size(), [&](std::size_t i) {
    clutterest::Rng rng(clutterest::derive_seed(11, i));
    double s = 0;
    for (int k = 0; k < 1000; ++k) s += rng.normal();
    out[i] = s;
  });
  CHECK(out == work(1));
  pool.run(0, [](std::size_t) { FAIL("no item"); });
}

TEST_CASE("ThreadPool rethrows an item's exception and stays usable", "[core]") {
  clutterest::ThreadPool pool(2);
  CHECK_THROWS_WITH(pool.run(100,
                             [](std::size_t i) {
                               if (i == 17) throw std::runtime_error("item 17");
                             }),
                    "item 17");
  std::atomic<int> count{0};
  pool.run(50, [&](std::size_t) { count++; });
  CHECK(count == 50);
  CHECK_THROWS_AS(clutterest::ThreadPool(-1), clutterest::Error);
}

TEST_CASE("ThreadPool runs a run started from one of its items serially", "[core]") {
  clutterest::ThreadPool pool(2);
  std::vector<std::vector<int>> inner(8, std::vector<int>(5, 0));
  pool.run(inner.size(), [&](std::size_t i) { pool.run(5, [&](std::size_t j) { inner[i][j]++; }); });
  for (const auto& v : inner) CHECK(v == std::vector<int>(5, 1));
}

TEST_CASE("ThreadPoolSlot makes a pool per owner and per thread count", "[core]") {
  clutterest::ThreadPoolSlot a;
  clutterest::ThreadPool& p2 = a.get(2);
  CHECK(p2.size() == 2);
  CHECK(&a.get(2) == &p2);
  CHECK(a.get(3).size() == 3);
  const clutterest::ThreadPoolSlot b = a;  // a copy starts without one
  clutterest::ThreadPoolSlot c = b;
  CHECK(&c.get(3) != &a.get(3));
  std::atomic<int> count{0};
  c.get(3).run(10, [&](std::size_t) { count++; });
  CHECK(count == 10);
}
