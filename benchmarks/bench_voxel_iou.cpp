// Solid voxel IoU (geometry/voxel_iou.hpp) of a closed mesh and an anisotropically scaled copy,
// as in the scale labels (IoU(alpha * Y_hat, Y) >= 0.75, seed Eq. 2).
//   build/<dir>/benchmarks/bench_voxel_iou --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "clutterest/geometry/voxel_iou.hpp"

using namespace clutterest;

namespace {
// Closed UV sphere (radius 1, `rings` x `segments`), stretched to an ellipsoid of semi-axes
// `axes` (metres); 2 * segments * (rings - 1) faces.
TriangleMesh ellipsoid(const Vec3& axes, int rings, int segments) {
  std::vector<Vec3> pts{Vec3(0, 0, 1)};
  for (int i = 1; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      const double th = M_PI * i / rings, ph = 2 * M_PI * j / segments;
      pts.emplace_back(float(std::sin(th) * std::cos(ph)), float(std::sin(th) * std::sin(ph)), float(std::cos(th)));
    }
  }
  pts.emplace_back(0, 0, -1);
  TriangleMesh m;
  m.vertices.resize(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) m.vertices.col(i) = axes.cwiseProduct(pts[i]);
  auto ring = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  const int south = static_cast<int>(pts.size()) - 1;
  std::vector<int> idx;
  for (int j = 0; j < segments; ++j) {
    idx.insert(idx.end(), {0, ring(1, j), ring(1, j + 1)});
    idx.insert(idx.end(), {south, ring(rings - 1, j + 1), ring(rings - 1, j)});
    for (int i = 1; i + 1 < rings; ++i) {
      idx.insert(idx.end(), {ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      idx.insert(idx.end(), {ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  }
  m.faces.resize(3, static_cast<Eigen::Index>(idx.size() / 3));
  for (std::size_t i = 0; i < idx.size(); ++i) m.faces(i % 3, i / 3) = idx[i];
  return m;
}

// Args: voxels across the larger extent, sphere rings (faces = 4 * rings * (rings - 1)).
void BM_VoxelIouMesh(benchmark::State& state) {
  const int cells = static_cast<int>(state.range(0)), rings = static_cast<int>(state.range(1));
  const TriangleMesh truth = ellipsoid(Vec3(0.03f, 0.08f, 0.1f), rings, 2 * rings);
  const TriangleMesh estimate = scaled(truth, Vec3(1.1f, 0.9f, 1.05f));
  double iou = 0.0;
  for (auto _ : state) benchmark::DoNotOptimize(iou = voxel_iou_cells(estimate, truth, cells));
  state.counters["faces"] = static_cast<double>(truth.num_faces());
  state.counters["iou"] = iou;
}
BENCHMARK(BM_VoxelIouMesh)
    ->Args({32, 32})
    ->Args({64, 32})
    ->Args({64, 64})
    ->Args({128, 64})
    ->Unit(benchmark::kMicrosecond);

void BM_VoxelIouCloud(benchmark::State& state) {
  const TriangleMesh truth = ellipsoid(Vec3(0.03f, 0.08f, 0.1f), 32, 64);
  const Cloud a = truth.vertices, b = scaled(truth, Vec3(1.1f, 0.9f, 1.05f)).vertices;
  for (auto _ : state) benchmark::DoNotOptimize(voxel_iou(a, b, 0.2f / 64));
  state.counters["points"] = static_cast<double>(a.cols());
}
BENCHMARK(BM_VoxelIouCloud)->Unit(benchmark::kMicrosecond);
}  // namespace

BENCHMARK_MAIN();
