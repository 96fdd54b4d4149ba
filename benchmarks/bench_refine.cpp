// Proposal refinement benchmarks (issue 3; BENCHMARKS.md "## Proposal refinement").
//
//   bench_refine                         run the benchmarks
//   bench_refine --export=DIR            also write DIR/{model.clt, partial.f32, initial.f32,
//                                        refined.f32} for benchmarks/torch_reference.py
//
// FLOP count assumed per proposal-iteration: 8704 = forward 2 (3*32 + 32*32 + 32*32 + 32) plus
// the same again for the backward pass to the input (activations, scale, bias, sigmoid and the
// Adam update not counted). The final forward-only evaluation after the last step is not
// counted either, so gflops and peak_fraction are lower bounds.

#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "clutterest/core/parallel.hpp"
#include "clutterest/implicit/hyper_implicit.hpp"
#include "clutterest/nn/kernel_backends.hpp"
#include "clutterest/nn/model_file.hpp"
#include "clutterest/refine/proposal_refiner.hpp"

using namespace clutterest;

namespace {

constexpr double kFlopsPerProposalIteration = 8704.0;
constexpr Eigen::Index kProposals = 16384;
constexpr int kIterations = 20;

// ---- single-core FP32 FMA peak probe --------------------------------------------------------
// 12 independent accumulators of the kernel's backend (nn/kernel_backends.hpp) in named
// registers (an array in a rolled loop would spill), started from different values so that the
// compiler cannot merge the chains. On the Portable backend (no AVX2) it measures that backend's
// arrays, not the core's peak.
using ProbeBackend = nn::kernel::Best;
__attribute__((noinline)) float fma_probe(long iterations) {
  using B = ProbeBackend;
  using V = B::V;
  V a0 = B::set1(0.0f), a1 = B::set1(1.0f), a2 = B::set1(2.0f), a3 = B::set1(3.0f), a4 = B::set1(4.0f),
    a5 = B::set1(5.0f), a6 = B::set1(6.0f), a7 = B::set1(7.0f), a8 = B::set1(8.0f), a9 = B::set1(9.0f),
    a10 = B::set1(10.0f), a11 = B::set1(11.0f);
  const V m = B::set1(0.999999f), c = B::set1(1e-7f);
  for (long i = 0; i < iterations; ++i) {
    a0 = B::fma(a0, m, c);
    a1 = B::fma(a1, m, c);
    a2 = B::fma(a2, m, c);
    a3 = B::fma(a3, m, c);
    a4 = B::fma(a4, m, c);
    a5 = B::fma(a5, m, c);
    a6 = B::fma(a6, m, c);
    a7 = B::fma(a7, m, c);
    a8 = B::fma(a8, m, c);
    a9 = B::fma(a9, m, c);
    a10 = B::fma(a10, m, c);
    a11 = B::fma(a11, m, c);
  }
  alignas(64) float lanes[12][B::lanes];
  const V all[12] = {a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11};
  float sum = 0.0f;
  for (int k = 0; k < 12; ++k) {
    B::store(lanes[k], all[k]);
    for (int l = 0; l < B::lanes; ++l) sum += lanes[k][l];
  }
  return sum;
}
constexpr double kFlopsPerProbeIteration = 12.0 * ProbeBackend::lanes * 2;

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// GFLOP/s of the probe (thread CPU time, so other processes on the core do not lower it),
/// best of 5 runs of ~40 ms, measured once per process.
double peak_gflops() {
  static const double peak = [] {
    double best = 0.0;
    long n = 20'000'000;
    for (int r = 0; r < 5; ++r) {
      benchmark::DoNotOptimize(n);
      const double t0 = thread_cpu_seconds();
      benchmark::DoNotOptimize(fma_probe(n));
      const double s = thread_cpu_seconds() - t0;
      best = std::max(best, kFlopsPerProbeIteration * n / s * 1e-9);
    }
    return best;
  }();
  return peak;
}

// ---- the benchmark object -------------------------------------------------------------------

nn::HyperNetworkArchitecture bench_architecture() {
  nn::HyperNetworkArchitecture a;  // PointNet 3-64-128-256, trunk 256, implicit 3-32-32-32-1
  return a;
}

/// A random partial cloud (a noisy box top in normalised units).
Cloud bench_partial(std::uint64_t seed) {
  Rng rng(seed);
  Cloud c(3, 512);
  for (Eigen::Index i = 0; i < c.cols(); ++i)
    c.col(i) = Vec3(static_cast<float>(rng.uniform(-0.5, 0.5)), static_cast<float>(rng.uniform(-0.3, 0.3)),
                    static_cast<float>(0.4 + rng.normal(0.0, 0.01)));
  return c;
}

/// The implicit of object `index`: a random hyper-network's output for a random partial.
HyperImplicit bench_implicit(const nn::HyperNetwork& net, std::uint64_t index) {
  return HyperImplicit(net.architecture.implicit, net.forward_one(bench_partial(derive_seed(7, index))));
}

const nn::HyperNetwork& bench_network() {
  static const nn::HyperNetwork net(bench_architecture(), 2024);
  return net;
}

ProposalRefiner<HyperImplicit> bench_refiner() {
  ProposalRefiner<HyperImplicit> r;  // seed settings: Adam lr 0.1, keep final, clamp box 0.6
  r.settings.proposals = kProposals;
  r.settings.iterations = kIterations;
  return r;
}

void set_counters(benchmark::State& state, double proposal_iterations) {
  state.counters["proposal_iters_per_s"] =
      benchmark::Counter(proposal_iterations, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["gflops"] = benchmark::Counter(proposal_iterations * kFlopsPerProposalIteration * 1e-9,
                                                benchmark::Counter::kIsIterationInvariantRate);
  // Against the single-core probe; for the multi-threaded case divide by the thread count.
  state.counters["peak_fraction"] =
      benchmark::Counter(proposal_iterations * kFlopsPerProposalIteration * 1e-9 / peak_gflops(),
                         benchmark::Counter::kIsIterationInvariantRate);
}

void refine_hyperpcr_16384x20(benchmark::State& state) {
  const HyperImplicit f = bench_implicit(bench_network(), 0);
  const auto refiner = bench_refiner();
  std::uint64_t seed = 1;
  for (auto _ : state) {
    RefineResult r = refiner.refine(f, seed);
    benchmark::DoNotOptimize(r.proposals.data());
  }
  set_counters(state, static_cast<double>(kProposals) * kIterations);
  state.counters["peak_gflops_probe"] = peak_gflops();
  state.counters["flops_per_proposal_iter"] = kFlopsPerProposalIteration;
}
BENCHMARK(refine_hyperpcr_16384x20)->Unit(benchmark::kMillisecond);

/// Eigen reference path (nn/implicit_mlp.hpp), for comparison with the fused kernel.
struct ReferenceImplicit {
  HyperImplicit f;
  void evaluate(const Cloud& p, Scalars& g) const { f.evaluate_reference(p, g); }
  void gradient(const Cloud& p, Scalars& g, Cloud& dg) const { f.gradient_reference(p, g, dg); }
};
void refine_hyperpcr_16384x20_eigen_reference(benchmark::State& state) {
  const ReferenceImplicit f{bench_implicit(bench_network(), 0)};
  ProposalRefiner<ReferenceImplicit> refiner;
  refiner.settings.proposals = kProposals;
  refiner.settings.iterations = kIterations;
  for (auto _ : state) {
    RefineResult r = refiner.refine(f, 1);
    benchmark::DoNotOptimize(r.proposals.data());
  }
  set_counters(state, static_cast<double>(kProposals) * kIterations);
}
BENCHMARK(refine_hyperpcr_16384x20_eigen_reference)->Unit(benchmark::kMillisecond);

/// 20 objects (each its own implicit and seed) with parallel_for on Arg threads.
void refine_hyperpcr_20_objects(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  std::vector<HyperImplicit> objects;
  for (int i = 0; i < 20; ++i) objects.push_back(bench_implicit(bench_network(), static_cast<std::uint64_t>(i)));
  const auto refiner = bench_refiner();
  timespec c0{}, c1{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
  for (auto _ : state) {
    std::vector<Eigen::Index> accepted(20);
    parallel_for(20, threads,
                 [&](std::size_t i) { accepted[i] = refiner.refine(objects[i], derive_seed(1, i)).points.cols(); });
    benchmark::DoNotOptimize(accepted.data());
  }
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
  // CPU time of all threads per iteration: with free cores, wall time = this / threads, so the
  // speed-up over one thread follows from it even on a loaded machine.
  const double cpu = static_cast<double>(c1.tv_sec - c0.tv_sec) + 1e-9 * static_cast<double>(c1.tv_nsec - c0.tv_nsec);
  state.counters["process_cpu_ms"] = 1e3 * cpu / static_cast<double>(state.iterations());
  set_counters(state, 20.0 * static_cast<double>(kProposals) * kIterations);
}
BENCHMARK(refine_hyperpcr_20_objects)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

void fma_peak_probe(benchmark::State& state) {
  long n = 1'000'000;
  for (auto _ : state) {
    benchmark::DoNotOptimize(n);
    benchmark::DoNotOptimize(fma_probe(n));
  }
  state.counters["gflops"] =
      benchmark::Counter(kFlopsPerProbeIteration * n * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(fma_peak_probe)->Unit(benchmark::kMillisecond);

// ---- export for the PyTorch reference --------------------------------------------------------

void write_matrix(const std::string& path, const Eigen::MatrixXf& m) {
  std::ofstream f(path, std::ios::binary);
  const std::uint32_t rows = static_cast<std::uint32_t>(m.rows()), cols = static_cast<std::uint32_t>(m.cols());
  f.write(reinterpret_cast<const char*>(&rows), 4);
  f.write(reinterpret_cast<const char*>(&cols), 4);
  f.write(reinterpret_cast<const char*>(m.data()), static_cast<std::streamsize>(m.size() * 4));
  CLUTTEREST_CHECK(f.good(), "cannot write " + path);
}

/// DIR/model.clt (network "shape"), partial.f32 (the input cloud), initial.f32 (proposals
/// before refinement) and refined.f32 (ours after 20 Adam iterations, clamped to the box
/// [-0.6, 0.6]^3 after every step, as the reference does). Matrices: u32 rows, u32 cols, float32 column-major.
void export_case(const std::string& dir) {
  nn::ModelFile m;
  m.set_meta("created_by", "bench_refine --export");
  m.networks.push_back(nn::make_record("shape", bench_network()));
  nn::save_model(dir + "/model.clt", m);
  const Cloud partial = bench_partial(derive_seed(7, 0));
  write_matrix(dir + "/partial.f32", partial);
  auto refiner = bench_refiner();
  Cloud initial;
  refiner.sampler.sample(kProposals, 1, initial);
  write_matrix(dir + "/initial.f32", initial);
  const RefineResult r = refiner.refine_from(bench_implicit(bench_network(), 0), initial);
  write_matrix(dir + "/refined.f32", r.proposals);
  write_matrix(dir + "/params.f32", bench_implicit(bench_network(), 0).parameters());
  const auto t0 = std::chrono::steady_clock::now();
  const int reps = 5;
  for (int k = 0; k < reps; ++k)
    benchmark::DoNotOptimize(refiner.refine_from(bench_implicit(bench_network(), 0), initial));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
  std::printf("exported to %s; ours: %.2f ms per object (incl. hyper-network), %.3g proposal-iterations/s\n",
              dir.c_str(), s * 1e3, kProposals * kIterations / s);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--export=", 9) == 0) {
      export_case(argv[i] + 9);
    } else {
      args.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  // peak_fraction needs the probe: add it to every refinement run's report via a global context.
  benchmark::AddCustomContext("peak_gflops_probe", std::to_string(peak_gflops()));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
