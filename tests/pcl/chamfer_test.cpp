#include "clutterest/pcl/chamfer.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "clutterest/core/random.hpp"

using namespace clutterest;

namespace {
Cloud random_cloud(Eigen::Index n, std::uint64_t seed, float shift = 0.0f) {
  Rng rng(seed);
  Cloud c(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) c(d, i) = shift + static_cast<float>(rng.uniform(-0.1, 0.1));
  }
  return c;
}

double brute_force_mean(const Cloud& a, const Cloud& b) {
  auto directed = [](const Cloud& q, const Cloud& t) {
    double sum = 0.0;
    for (Eigen::Index i = 0; i < q.cols(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < t.cols(); ++j) {
        best = std::min(best, (q.col(i).cast<double>() - t.col(j).cast<double>()).squaredNorm());
      }
      sum += std::sqrt(best);
    }
    return sum / q.cols();
  };
  return 0.5 * (directed(a, b) + directed(b, a));
}
}  // namespace

TEST_CASE("chamfer_distance_pcl: exact hand case", "[pcl][chamfer]") {
  Cloud a(3, 1);
  a << 0, 0, 0;
  Cloud b(3, 2);
  b << 1, 3, 0, 0, 0, 0;
  const ChamferResult r = chamfer_distance_pcl(a, b);
  CHECK(r.mean == 1.5);
  CHECK(r.mean_squared == 3.0);
  CHECK(r.mean_a_to_b == 1.0);
  CHECK(r.mean_b_to_a == 2.0);
}

TEST_CASE("chamfer_distance_pcl: equals the core Chamfer and brute force", "[pcl][chamfer]") {
  for (int trial = 0; trial < 3; ++trial) {
    const Cloud a = random_cloud(400 + 300 * trial, 1 + trial);
    const Cloud b = random_cloud(700 - 100 * trial, 11 + trial, 0.01f * trial);
    const ChamferResult core = chamfer_distance(a, b);
    const ChamferResult via_pcl = chamfer_distance_pcl(a, b);
    // Same nearest neighbours, float squared distances up to rounding, same summation order.
    CHECK(via_pcl.mean == Approx(core.mean).epsilon(1e-6));
    CHECK(via_pcl.mean_squared == Approx(core.mean_squared).epsilon(1e-6));
    CHECK(via_pcl.mean_a_to_b == Approx(core.mean_a_to_b).epsilon(1e-6));
    CHECK(via_pcl.mean_b_to_a == Approx(core.mean_b_to_a).epsilon(1e-6));
    CHECK(via_pcl.mean == Approx(brute_force_mean(a, b)).epsilon(1e-5));
  }
}

TEST_CASE("chamfer_distance_pcl: bad input throws clutterest::Error", "[pcl][chamfer]") {
  const Cloud ok = random_cloud(5, 1);
  CHECK_THROWS_AS(chamfer_distance_pcl(ok, Cloud(3, 0)), Error);
  Cloud nan = ok;
  nan(0, 0) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(chamfer_distance_pcl(nan, ok), Error);
  CHECK_THROWS_AS(chamfer_distance_pcl(to_pcl(ok), to_pcl(nan)), Error);
  CHECK_THROWS_AS(chamfer_distance_pcl(to_pcl(ok), nullptr), Error);
}
