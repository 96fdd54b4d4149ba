// Chamfer distance through PCL's kd-tree (pcl/chamfer.hpp, pcl::KdTreeFLANN), 100k vs 100k
// surface points, single thread: the reference for bench_chamfer.
//   build/<dir>/benchmarks/bench_chamfer_pcl --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include "clutterest/geometry/sampling.hpp"
#include "clutterest/objects/primitives.hpp"
#include "clutterest/pcl/chamfer.hpp"

using namespace clutterest;

namespace {
// The box [lo, hi] (objects/primitives.hpp's make_box, moved).
TriangleMesh box(const Vec3& lo, const Vec3& hi) {
  TriangleMesh m = make_box(hi - lo);
  m.vertices.colwise() += 0.5f * (lo + hi);
  return m;
}

// The same clouds as bench_chamfer.
void BM_ChamferPcl(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  const auto a = to_pcl(sample_surface(box(Vec3(0, 0, 0), Vec3(0.06f, 0.158f, 0.21f)), n, 1));
  const auto b = to_pcl(sample_surface(box(Vec3(0.004f, -0.003f, 0), Vec3(0.066f, 0.16f, 0.2f)), n, 2));
  for (auto _ : state) benchmark::DoNotOptimize(chamfer_distance_pcl(a, b));
  state.SetItemsProcessed(state.iterations() * 2 * n);
}
BENCHMARK(BM_ChamferPcl)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
}  // namespace

BENCHMARK_MAIN();
