#include "clutterest/geometry/chamfer.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "clutterest/core/random.hpp"

using namespace clutterest;

namespace {
Cloud random_cloud(Eigen::Index n, std::uint64_t seed, const Vec3& offset = Vec3::Zero()) {
  Rng rng(seed);
  Cloud c(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) c(d, i) = offset[d] + static_cast<float>(rng.uniform(-0.1, 0.1));
  }
  return c;
}

// The definition, by brute force in double.
ChamferResult brute_force(const Cloud& a, const Cloud& b) {
  auto directed = [](const Cloud& q, const Cloud& t, double& mean, double& mean_sq) {
    mean = mean_sq = 0.0;
    for (Eigen::Index i = 0; i < q.cols(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < t.cols(); ++j) {
        best = std::min(best, (q.col(i).cast<double>() - t.col(j).cast<double>()).squaredNorm());
      }
      mean += std::sqrt(best);
      mean_sq += best;
    }
    mean /= q.cols();
    mean_sq /= q.cols();
  };
  double ab, ab2, ba, ba2;
  directed(a, b, ab, ab2);
  directed(b, a, ba, ba2);
  ChamferResult r;
  r.mean_a_to_b = ab;
  r.mean_b_to_a = ba;
  r.mean = 0.5 * (ab + ba);
  r.mean_squared = 0.5 * (ab2 + ba2);
  return r;
}
}  // namespace

TEST_CASE("chamfer_distance: exact values on hand cases", "[geometry][chamfer]") {
  Cloud a(3, 1);
  a << 0, 0, 0;
  Cloud b(3, 2);
  b << 1, 3,  //
      0, 0,   //
      0, 0;
  // d_AB = 1; d_BA = (1 + 3) / 2 = 2; squared: 1 and (1 + 9) / 2 = 5.
  const ChamferResult r = chamfer_distance(a, b);
  CHECK(r.mean_a_to_b == 1.0);
  CHECK(r.mean_b_to_a == 2.0);
  CHECK(r.mean == 1.5);
  CHECK(r.mean_squared == 3.0);
  // Symmetric in its arguments (the directed parts swap).
  const ChamferResult s = chamfer_distance(b, a);
  CHECK(s.mean == r.mean);
  CHECK(s.mean_squared == r.mean_squared);
  CHECK(s.mean_a_to_b == r.mean_b_to_a);

  // A unit grid shifted by (0.3, 0, 0) against itself: every nearest distance is 0.3.
  Cloud g(3, 27), h(3, 27);
  for (int i = 0; i < 27; ++i) g.col(i) = Vec3(float(i % 3), float((i / 3) % 3), float(i / 9));
  h = g.colwise() + Vec3(0.3f, 0.0f, 0.0f);
  const ChamferResult t = chamfer_distance(g, h);
  CHECK(t.mean == Approx(0.3).epsilon(1e-6));
  CHECK(t.mean_squared == Approx(0.09).epsilon(1e-6));

  CHECK(chamfer_distance(g, g).mean == 0.0);
  CHECK(chamfer_distance(g, g).mean_squared == 0.0);
}

TEST_CASE("chamfer_distance: matches brute force on random clouds", "[geometry][chamfer]") {
  for (int trial = 0; trial < 4; ++trial) {
    const Cloud a = random_cloud(300 + 200 * trial, 10 + trial);
    const Cloud b = random_cloud(500 - 50 * trial, 20 + trial, Vec3(0.02f * trial, 0.0f, 0.01f));
    const ChamferResult ref = brute_force(a, b);
    const ChamferResult r = chamfer_distance(a, b);
    CHECK(r.mean == Approx(ref.mean).epsilon(1e-5));
    CHECK(r.mean_squared == Approx(ref.mean_squared).epsilon(1e-5));
    CHECK(r.mean_a_to_b == Approx(ref.mean_a_to_b).epsilon(1e-5));
    CHECK(r.mean_b_to_a == Approx(ref.mean_b_to_a).epsilon(1e-5));
    // Prebuilt trees give the same answer.
    const KdTree ta(a), tb(b);
    CHECK(chamfer_distance(ta, tb).mean == r.mean);
  }
}

TEST_CASE("chamfer_distance: identical for every thread count", "[geometry][chamfer]") {
  const Cloud a = random_cloud(20000, 1);
  const Cloud b = random_cloud(15000, 2, Vec3(0.01f, 0.0f, 0.0f));
  const ChamferResult one = chamfer_distance(a, b, 1);
  const ChamferResult two = chamfer_distance(a, b, 2);
  const ChamferResult all = chamfer_distance(a, b, 0);
  CHECK(one.mean == two.mean);
  CHECK(one.mean_squared == two.mean_squared);
  CHECK(one.mean == all.mean);
  const KdTree tb(b);
  const Eigen::VectorXf d = nearest_distances(a, tb, 2);
  double sum = 0.0;
  for (Eigen::Index i = 0; i < d.size(); ++i) sum += d[i];
  CHECK(sum / d.size() == Approx(one.mean_a_to_b).epsilon(1e-6));
  CHECK(directed_distance(a, tb, 2).mean == one.mean_a_to_b);
}

TEST_CASE("chamfer_distance: bad input throws clutterest::Error", "[geometry][chamfer]") {
  const Cloud ok = random_cloud(10, 1);
  CHECK_THROWS_AS(chamfer_distance(Cloud(3, 0), ok), Error);
  CHECK_THROWS_AS(chamfer_distance(ok, Cloud(3, 0)), Error);
  Cloud nan = ok;
  nan(2, 3) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(chamfer_distance(ok, nan), Error);
  CHECK_THROWS_AS(chamfer_distance(ok, ok, -1), Error);
  const KdTree t(ok);
  CHECK_THROWS_AS(directed_distance(nan, t), Error);
}
