// Chamfer distance (geometry/chamfer.hpp, nanoflann kd-tree): 100k vs 100k surface points.
//   build/<dir>/benchmarks/bench_chamfer --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include "clutterest/geometry/chamfer.hpp"
#include "clutterest/geometry/sampling.hpp"
#include "clutterest/objects/primitives.hpp"

using namespace clutterest;

namespace {
// The box [lo, hi] (objects/primitives.hpp's make_box, moved).
TriangleMesh box(const Vec3& lo, const Vec3& hi) {
  TriangleMesh m = make_box(hi - lo);
  m.vertices.colwise() += 0.5f * (lo + hi);
  return m;
}

// "Estimate" and "truth": surface samples of a cracker-box-sized box and of a slightly larger,
// shifted one (metres).
struct Clouds {
  Cloud a, b;
  explicit Clouds(Eigen::Index n)
      : a(sample_surface(box(Vec3(0, 0, 0), Vec3(0.06f, 0.158f, 0.21f)), n, 1)),
        b(sample_surface(box(Vec3(0.004f, -0.003f, 0), Vec3(0.066f, 0.16f, 0.2f)), n, 2)) {}
};

void BM_Chamfer(benchmark::State& state) {
  const Clouds c(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  for (auto _ : state) benchmark::DoNotOptimize(chamfer_distance(c.a, c.b, threads));
  state.SetItemsProcessed(state.iterations() * 2 * state.range(0));  // queries
}
BENCHMARK(BM_Chamfer)
    ->Args({10000, 1})
    ->Args({100000, 1})
    ->Args({100000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_ChamferPrebuiltTrees(benchmark::State& state) {
  const Clouds c(state.range(0));
  const KdTree ta(c.a), tb(c.b);
  for (auto _ : state) benchmark::DoNotOptimize(chamfer_distance(ta, tb, 1));
  state.SetItemsProcessed(state.iterations() * 2 * state.range(0));
}
BENCHMARK(BM_ChamferPrebuiltTrees)->Arg(100000)->Unit(benchmark::kMillisecond);

void BM_KdTreeBuild(benchmark::State& state) {
  const Clouds c(state.range(0));
  for (auto _ : state) {
    KdTree t(c.a);
    benchmark::DoNotOptimize(t.size());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_KdTreeBuild)->Arg(100000)->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
