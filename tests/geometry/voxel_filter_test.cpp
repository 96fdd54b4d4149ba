#include "clutterest/geometry/voxel_filter.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <tuple>
#include <vector>

#include "clutterest/core/random.hpp"

using namespace clutterest;

namespace {
Cloud random_cloud(Eigen::Index n, float extent, std::uint64_t seed) {
  Rng rng(seed);
  Cloud c(3, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) c(k, i) = static_cast<float>(rng.uniform(-extent, extent));
  return c;
}
}  // namespace

TEST_CASE("voxel filter: one weighted centroid per occupied voxel, independent of input order", "[voxel]") {
  // Two points in voxel (0,0,0), one in (1,0,0) and one in (-1,0,0) for v = 0.01.
  Cloud c(3, 4);
  c << 0.002f, 0.004f, 0.015f, -0.005f,  //
      0.001f, 0.003f, 0.005f, 0.005f,    //
      0.0f, 0.002f, 0.001f, 0.001f;
  const WeightedCloud f = voxel_filter(WeightedCloud::from_view(c), 0.01f);
  REQUIRE(f.size() == 3);
  // Ascending keys: (-1,0,0), (0,0,0), (1,0,0).
  CHECK(f.points.col(0).isApprox(Vec3(-0.005f, 0.005f, 0.001f)));
  CHECK(f.points.col(1).isApprox(Vec3(0.003f, 0.002f, 0.001f)));
  CHECK(f.points.col(2).isApprox(Vec3(0.015f, 0.005f, 0.001f)));
  CHECK(f.weights[1] == 2.0f);
  CHECK(f.views == std::vector<std::uint16_t>{1, 1, 1});

  // Brute force on a random cloud: the count of distinct voxels, and order independence.
  const Cloud r = random_cloud(3000, 0.05f, 3);
  const float v = 0.007f;
  std::set<std::tuple<int, int, int>> keys;
  for (Eigen::Index i = 0; i < r.cols(); ++i)
    keys.emplace(static_cast<int>(std::floor(r(0, i) / v)), static_cast<int>(std::floor(r(1, i) / v)),
                 static_cast<int>(std::floor(r(2, i) / v)));
  const Cloud d = voxel_downsample(r, v);
  CHECK(d.cols() == static_cast<Eigen::Index>(keys.size()));
  Cloud reversed = r.rowwise().reverse();
  CHECK(voxel_downsample(reversed, v).isApprox(d, 1e-6f));  // same voxels, same order
  CHECK(voxel_filter(WeightedCloud::from_view(r), v).weights.sum() == Approx(3000.0f));
}

TEST_CASE("voxel merge: views add across the inputs, take the maximum within each", "[voxel]") {
  WeightedCloud model;
  model.points.resize(3, 2);
  model.points << 0.001f, 0.021f, 0.0f, 0.0f, 0.0f, 0.0f;
  model.weights = Scalars::Constant(2, 3.0f);
  model.views = {2, 5};
  Cloud view(3, 3);
  view << 0.002f, 0.003f, 0.041f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f;
  const WeightedCloud m = voxel_merge(model, WeightedCloud::from_view(view), 0.01f);
  REQUIRE(m.size() == 3);
  CHECK(m.views == std::vector<std::uint16_t>{3, 5, 1});  // seen again, not seen now, new
  CHECK(m.weights[0] == 5.0f);
  CHECK(m.points(0, 0) == Approx((3.0f * 0.001f + 0.002f + 0.003f) / 5.0f));
  CHECK(m.points(0, 1) == Approx(0.021f));
}

TEST_CASE("bounded voxel merge keeps at most max_points by coarsening, deterministically", "[voxel]") {
  const Cloud r = random_cloud(20000, 0.1f, 5);
  BoundedVoxelSettings s;
  s.voxel = 0.003f;
  s.max_points = 1000;
  const BoundedVoxelResult a = bounded_voxel_merge(WeightedCloud{}, WeightedCloud::from_view(r), s);
  CHECK(a.cloud.size() <= 1000);
  CHECK(a.rounds >= 1);
  CHECK(a.voxel == Approx(0.003f * std::pow(1.25f, static_cast<float>(a.rounds))));
  CHECK(a.cloud.weights.sum() == Approx(20000.0f));
  // One round fewer would not have fitted.
  CHECK(voxel_filter(WeightedCloud::from_view(r), a.voxel / 1.25f).size() > 1000);
  const BoundedVoxelResult b = bounded_voxel_merge(WeightedCloud{}, WeightedCloud::from_view(r), s);
  CHECK(b.cloud.points == a.cloud.points);
  // Under the bound: no coarsening.
  s.max_points = 100000;
  CHECK(bounded_voxel_merge(WeightedCloud{}, WeightedCloud::from_view(r), s).rounds == 0);
}

TEST_CASE("voxel filters reject bad input", "[voxel]") {
  Cloud c = random_cloud(10, 0.1f, 1);
  CHECK_THROWS_AS(voxel_downsample(c, 0.0f), Error);
  CHECK_THROWS_AS(voxel_downsample(c, std::numeric_limits<float>::quiet_NaN()), Error);
  c(1, 3) = std::numeric_limits<float>::infinity();
  CHECK_THROWS_AS(voxel_downsample(c, 0.01f), Error);
  Cloud far(3, 1);
  far << 1e5f, 0.0f, 0.0f;
  CHECK_THROWS_AS(voxel_downsample(far, 0.003f), Error);  // beyond 2^20 voxels
  WeightedCloud w = WeightedCloud::from_view(random_cloud(4, 0.1f, 2));
  w.views.pop_back();
  CHECK_THROWS_AS(voxel_filter(w, 0.01f), Error);
  BoundedVoxelSettings s;
  s.growth = 1.0f;
  CHECK_THROWS_AS(bounded_voxel_merge(WeightedCloud{}, WeightedCloud{}, s), Error);
}

namespace stratified_test {
// k voxels of size 0.01 along x, voxel i holding 1 + i * crowd points.
Cloud voxel_rows(int k, int crowd) {
  std::vector<Vec3> pts;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j <= i * crowd; ++j) pts.emplace_back(0.01f * i + 0.005f + 1e-5f * (j % 100), 0.005f, 0.005f);
  Cloud c(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) c.col(static_cast<Eigen::Index>(i)) = pts[i];
  return c;
}
int voxel_of(const Cloud& c, Eigen::Index i) { return static_cast<int>(std::floor(c(0, i) / 0.01f)); }
}  // namespace stratified_test

TEST_CASE("stratified subsample: one point per voxel first, then the rest, all distinct", "[voxel]") {
  using namespace stratified_test;
  const Cloud c = voxel_rows(10, 5);  // 10 voxels, 1 + 5 i points each: 235 points
  REQUIRE(c.cols() == 235);
  for (const Eigen::Index n : {Eigen::Index{4}, Eigen::Index{10}, Eigen::Index{37}, Eigen::Index{235}}) {
    const std::vector<Eigen::Index> idx = stratified_subsample(c, n, 0.01f, 3);
    REQUIRE(static_cast<Eigen::Index>(idx.size()) == n);
    CHECK(std::set<Eigen::Index>(idx.begin(), idx.end()).size() == idx.size());
    std::set<int> voxels;
    for (const Eigen::Index i : idx) voxels.insert(voxel_of(c, i));
    CHECK(static_cast<Eigen::Index>(voxels.size()) == std::min<Eigen::Index>(n, 10));  // every voxel before a second
    // The first min(n, 10) indices are in distinct voxels.
    std::set<int> head;
    for (Eigen::Index i = 0; i < std::min<Eigen::Index>(n, 10); ++i)
      head.insert(voxel_of(c, idx[static_cast<std::size_t>(i)]));
    CHECK(static_cast<Eigen::Index>(head.size()) == std::min<Eigen::Index>(n, 10));
  }
  CHECK(stratified_subsample(c, 1000, 0.01f, 3).size() == 235);  // n beyond the cloud: every point
  CHECK(stratified_subsample(c, 0, 0.01f, 3).empty());
  CHECK(stratified_subsample(c, 20, 0.01f, 3) == stratified_subsample(c, 20, 0.01f, 3));
  CHECK(stratified_subsample(c, 20, 0.01f, 3) != stratified_subsample(c, 20, 0.01f, 4));
}

TEST_CASE("stratified subsample: a crowded voxel is kept no more often than any other", "[voxel]") {
  using namespace stratified_test;
  // Voxel 0 holds 2000 points, voxels 1..99 one each: 3 of 100 voxels are drawn, so voxel 0 should
  // be among them in 3 % of seeds (a draw of points instead would keep it in ~95 %).
  std::vector<Vec3> pts;
  for (int j = 0; j < 2000; ++j) pts.emplace_back(0.005f + 1e-6f * j, 0.005f, 0.005f);
  for (int i = 1; i < 100; ++i) pts.emplace_back(0.01f * i + 0.005f, 0.005f, 0.005f);
  Cloud c(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) c.col(static_cast<Eigen::Index>(i)) = pts[i];
  int crowded = 0;
  const int seeds = 4000;
  for (int s = 0; s < seeds; ++s) {
    const std::vector<Eigen::Index> idx = stratified_subsample(c, 3, 0.01f, static_cast<std::uint64_t>(s));
    for (const Eigen::Index i : idx) crowded += voxel_of(c, i) == 0;
  }
  // Binomial(4000, 0.03): mean 120, sd 10.8; +-5 sd.
  CHECK(crowded > 66);
  CHECK(crowded < 174);
}

TEST_CASE("stratified subsample rejects bad input", "[voxel]") {
  Cloud c = random_cloud(10, 0.1f, 1);
  CHECK_THROWS_WITH(stratified_subsample(c, 5, 0.0f, 1), Catch::Contains("voxel size must be positive"));
  CHECK_THROWS_WITH(stratified_subsample(c, -1, 0.01f, 1), Catch::Contains("n must be >= 0"));
  c(2, 4) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_WITH(stratified_subsample(c, 5, 0.01f, 1), Catch::Contains("NaN"));
}
