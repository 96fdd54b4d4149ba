#include "clutterest/geometry/kdtree.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

#include "clutterest/core/random.hpp"

using namespace clutterest;

namespace {
Cloud random_cloud(Eigen::Index n, std::uint64_t seed, float extent = 1.0f) {
  Rng rng(seed);
  Cloud c(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) c(d, i) = static_cast<float>(rng.uniform(-extent, extent));
  }
  return c;
}

// Squared distances from q to every point, ascending (the reference answer).
std::vector<float> brute_force_sorted(const Cloud& pts, const Vec3& q) {
  std::vector<float> d(static_cast<std::size_t>(pts.cols()));
  for (Eigen::Index i = 0; i < pts.cols(); ++i) d[i] = (pts.col(i) - q).squaredNorm();
  std::sort(d.begin(), d.end());
  return d;
}
}  // namespace

TEST_CASE("KdTree: nearest, knn and radius search match brute force", "[geometry][kdtree]") {
  const Cloud pts = random_cloud(2000, 1);
  const Cloud queries = random_cloud(200, 2, 1.2f);
  const KdTree tree(pts);
  REQUIRE(tree.size() == 2000);
  for (Eigen::Index q = 0; q < queries.cols(); ++q) {
    const Vec3 query = queries.col(q);
    const std::vector<float> ref = brute_force_sorted(pts, query);

    const Neighbor nn = tree.nearest(query);
    REQUIRE(nn.index >= 0);
    REQUIRE(nn.squared_distance == Approx(ref[0]).epsilon(1e-5).margin(1e-9));
    REQUIRE((pts.col(nn.index) - query).squaredNorm() == Approx(nn.squared_distance).epsilon(1e-5));

    const std::vector<Neighbor> knn = tree.knn(query, 7);
    REQUIRE(knn.size() == 7);
    for (int k = 0; k < 7; ++k) {
      REQUIRE(knn[k].squared_distance == Approx(ref[k]).epsilon(1e-5).margin(1e-9));
    }

    const float radius = 0.25f;
    const auto within =
        static_cast<std::size_t>(std::upper_bound(ref.begin(), ref.end(), radius * radius) - ref.begin());
    const std::vector<Neighbor> rs = tree.radius_search(query, radius);
    REQUIRE(rs.size() == within);
    for (std::size_t k = 0; k < rs.size(); ++k) {
      REQUIRE(rs[k].squared_distance <= radius * radius);
      if (k > 0) REQUIRE(rs[k - 1].squared_distance <= rs[k].squared_distance);
    }
  }
}

TEST_CASE("KdTree: exact hand cases, inclusive radius, k above size", "[geometry][kdtree]") {
  Cloud pts(3, 4);
  pts << 0, 1, 0, 0,  //
      0, 0, 2, 0,     //
      0, 0, 0, 3;
  const KdTree tree(pts);
  const Neighbor nn = tree.nearest(Vec3(0.9f, 0.0f, 0.0f));
  CHECK(nn.index == 1);
  CHECK(nn.squared_distance == Approx(0.01f));
  CHECK(nn.distance() == Approx(0.1f));
  // Radius exactly 2 from the origin reaches points 0, 1 and 2 (inclusive), not 3.
  const std::vector<Neighbor> rs = tree.radius_search(Vec3::Zero(), 2.0f);
  REQUIRE(rs.size() == 3);
  CHECK(rs[0].index == 0);
  CHECK(rs[1].index == 1);
  CHECK(rs[2].index == 2);
  CHECK(tree.radius_search(Vec3(10, 10, 10), 1.0f).empty());
  const std::vector<Neighbor> all = tree.knn(Vec3::Zero(), 10);
  REQUIRE(all.size() == 4);
  CHECK(all[3].index == 3);
  CHECK(all[3].squared_distance == 9.0f);
}

TEST_CASE("KdTree: survives moves, batch queries do not depend on threads", "[geometry][kdtree]") {
  const Cloud pts = random_cloud(5000, 3);
  KdTree a(pts);
  KdTree b = std::move(a);
  KdTree c(Cloud::Zero(3, 1));
  c = std::move(b);
  CHECK(c.points() == pts);
  const Cloud queries = random_cloud(10000, 4);
  const std::vector<Neighbor> one = c.nearest_neighbors(queries, 1);
  const std::vector<Neighbor> two = c.nearest_neighbors(queries, 2);
  REQUIRE(one.size() == 10000);
  for (std::size_t i = 0; i < one.size(); ++i) {
    REQUIRE(one[i].index == two[i].index);
    REQUIRE(one[i].squared_distance == two[i].squared_distance);
    REQUIRE(one[i].index == c.nearest(queries.col(static_cast<Eigen::Index>(i))).index);
  }
}

TEST_CASE("KdTree: bad input throws clutterest::Error", "[geometry][kdtree]") {
  CHECK_THROWS_AS(KdTree(Cloud(3, 0)), Error);
  Cloud nan = Cloud::Zero(3, 3);
  nan(1, 1) = std::nanf("");
  CHECK_THROWS_AS(KdTree(nan), Error);
  CHECK_THROWS_AS(KdTree(Cloud::Zero(3, 3), KdTree::Settings{0}), Error);
  const KdTree tree(Cloud::Zero(3, 3));
  CHECK_THROWS_AS(tree.knn(Vec3::Zero(), 0), Error);
  CHECK_THROWS_AS(tree.radius_search(Vec3::Zero(), -1.0f), Error);
  CHECK_THROWS_AS(tree.nearest_neighbors(nan), Error);
}
