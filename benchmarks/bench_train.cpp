// One training step of each hyper-network (docs/training.md): a batch of 32 examples built from
// views rendered like the training set (train/views.hpp), forward and backward through the
// encoder, the trunk, the head and the emitted implicit over the queries, then Adam. One and two
// threads (the result is bit-identical for any thread count, trainer.hpp). Counters:
// samples_per_s and GFLOP/s (multiply-adds of the forward pass counted twice, backward = twice
// the forward). The emitted implicit runs through the fused training kernel
// (nn/implicit_train_kernel.hpp) and the encoder's layers through the dense + ReLU kernel
// (nn/dense_kernel.hpp); the *_eigen cases run both through Eigen instead
// (TrainerSettings::implicit_kernel = encoder_kernel = false), the path before those kernels.
//
//   bench_train [--benchmark_filter=train_step_shape]

#include "clutterest/train/dataset.hpp"  // first: Eigen under the nn pragma

#include <benchmark/benchmark.h>
#include <malloc.h>

#include "clutterest/objects/catalogue.hpp"
#include "clutterest/estimate/model_io.hpp"

using namespace clutterest;

namespace {

constexpr int kBatch = 32;

// FLOP of one example's forward pass: per-point encoder, trunk, head, implicit over the queries.
double forward_flop(const nn::HyperNetworkArchitecture& a, Eigen::Index points, Eigen::Index queries) {
  double f = 0.0;
  int in = a.encoder.in_channels;
  for (int w : a.encoder.widths) {
    f += 2.0 * static_cast<double>(points) * in * w;
    in = w;
  }
  for (int w : a.trunk) {
    f += 2.0 * in * w;
    in = w;
  }
  f += 2.0 * in * static_cast<double>(a.implicit.parameter_count());
  double per_query = 0.0;
  for (int l = 0; l < a.implicit.layers(); ++l) per_query += 2.0 * a.implicit.in(l)*a.implicit.out(l);
  return f + per_query * static_cast<double>(queries);
}

struct Batches {
  std::vector<TrainingExample> shape, scale;
};

const Batches& batches() {
  static const Batches b = [] {
    const auto objects = ycb_catalogue();
    DatasetSettings ds;
    ds.threads = 2;
    const std::vector<PreparedView> views = generate_views(objects, ds, 0, kBatch, [](std::size_t) {});
    Batches out;
    for (int i = 0; i < kBatch; ++i) {
      out.shape.push_back(shape_example(views[static_cast<std::size_t>(i)], objects, ds.examples, derive_seed(5, i)));
      out.scale.push_back(scale_example(views[static_cast<std::size_t>(i)], ds.examples, derive_seed(6, i)));
    }
    return out;
  }();
  return b;
}

void run_step(benchmark::State& state, const nn::HyperNetworkArchitecture& arch,
              const std::vector<TrainingExample>& examples, bool kernels = true) {
  TrainerSettings ts;
  ts.threads = static_cast<int>(state.range(0));
  ts.implicit_kernel = kernels;
  ts.encoder_kernel = kernels;
  HyperTrainer trainer(nn::HyperNetwork(arch, 11), ts);
  std::vector<const TrainingExample*> batch;
  for (const auto& e : examples) batch.push_back(&e);
  double loss = 0.0;
  for (auto _ : state) loss += trainer.step(batch).loss;
  benchmark::DoNotOptimize(loss);
  const double samples = static_cast<double>(state.iterations()) * kBatch;
  state.counters["samples_per_s"] = benchmark::Counter(samples, benchmark::Counter::kIsRate);
  const double flop = 3.0 * forward_flop(arch, examples[0].input.cols(), examples[0].queries.cols());
  state.counters["GFLOP_per_s"] = benchmark::Counter(samples * flop * 1e-9, benchmark::Counter::kIsRate);
  // The sizes torch_train_reference.py must be given (its defaults).
  state.counters["points"] = static_cast<double>(examples[0].input.cols());
  state.counters["queries"] = static_cast<double>(examples[0].queries.cols());
}

void train_step_shape(benchmark::State& state) { run_step(state, shape_architecture(), batches().shape); }
void train_step_scale(benchmark::State& state) { run_step(state, scale_architecture(), batches().scale); }
void train_step_shape_eigen(benchmark::State& state) { run_step(state, shape_architecture(), batches().shape, false); }
void train_step_scale_eigen(benchmark::State& state) { run_step(state, scale_architecture(), batches().scale, false); }

}  // namespace

BENCHMARK(train_step_shape)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(train_step_scale)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(train_step_shape_eigen)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(train_step_scale_eigen)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// As in train_model: keep the large, short-lived training matrices in the heap (otherwise every
// forward pass maps and faults in fresh pages).
int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
