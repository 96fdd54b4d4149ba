#include "clutterest/pcl/search.hpp"

#include <catch2/catch.hpp>

#include <algorithm>

#include "clutterest/core/random.hpp"

using namespace clutterest;

namespace search_test {

::pcl::PointCloud<::pcl::PointXYZ>::Ptr random_cloud(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  auto c = std::make_shared<::pcl::PointCloud<::pcl::PointXYZ>>();
  for (std::size_t i = 0; i < n; ++i)
    c->push_back(::pcl::PointXYZ(static_cast<float>(rng.uniform(-0.1, 0.1)), static_cast<float>(rng.uniform(-0.1, 0.1)),
                                 static_cast<float>(rng.uniform(0.0, 0.05))));
  return c;
}

}  // namespace search_test

TEST_CASE("PclNanoflannSearch finds the same neighbours as PCL's FLANN kd-tree", "[pcl][search]") {
  const auto cloud = search_test::random_cloud(2000, 7);
  const auto queries = search_test::random_cloud(200, 8);
  for (const bool subset : {false, true}) {
    INFO("indices subset: " << subset);
    ::pcl::IndicesPtr idx;
    if (subset) {
      idx = std::make_shared<::pcl::Indices>();
      for (int i = 0; i < 2000; i += 3) idx->push_back(i);
    }
    PclNanoflannSearch ours;
    ::pcl::search::KdTree<::pcl::PointXYZ> flann;
    ours.setInputCloud(cloud, idx);
    flann.setInputCloud(cloud, idx);
    for (const auto& q : *queries) {
      for (const int k : {1, 5, 20}) {
        ::pcl::Indices ia, ib;
        std::vector<float> da, db;
        REQUIRE(ours.nearestKSearch(q, k, ia, da) == k);
        REQUIRE(flann.nearestKSearch(q, k, ib, db) == k);
        for (int i = 0; i < k; ++i) {
          CHECK(da[static_cast<std::size_t>(i)] == Approx(db[static_cast<std::size_t>(i)]).margin(1e-9));
          // the reported index is a point of the indexed set at the reported distance
          const auto& p = (*cloud)[static_cast<std::size_t>(ia[static_cast<std::size_t>(i)])];
          const float d2 = (p.getVector3fMap() - q.getVector3fMap()).squaredNorm();
          CHECK(d2 == Approx(da[static_cast<std::size_t>(i)]).margin(1e-9));
          if (subset) CHECK(ia[static_cast<std::size_t>(i)] % 3 == 0);
        }
      }
      ::pcl::Indices ra, rb;
      std::vector<float> rda, rdb;
      ours.radiusSearch(q, 0.02, ra, rda);
      flann.radiusSearch(q, 0.02, rb, rdb);
      std::sort(ra.begin(), ra.end());
      std::sort(rb.begin(), rb.end());
      CHECK(ra == rb);
      ::pcl::Indices capped;
      ours.radiusSearch(q, 0.02, capped, rda, 3);
      CHECK(capped.size() == std::min<std::size_t>(3, rb.size()));
    }
  }
}

TEST_CASE("PclNanoflannSearch refuses a null or empty cloud and a search before it has one", "[pcl][search]") {
  PclNanoflannSearch s;
  ::pcl::Indices i;
  std::vector<float> d;
  CHECK_THROWS_WITH(s.nearestKSearch(::pcl::PointXYZ(0, 0, 0), 1, i, d), Catch::Contains("before setInputCloud"));
  CHECK_THROWS_WITH(s.setInputCloud(nullptr), Catch::Contains("null cloud"));
  CHECK_THROWS_WITH(s.setInputCloud(std::make_shared<::pcl::PointCloud<::pcl::PointXYZ>>()),
                    Catch::Contains("empty cloud"));
}
