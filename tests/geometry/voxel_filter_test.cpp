#include "clutterest/geometry/voxel_filter.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <set>
#include <tuple>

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
