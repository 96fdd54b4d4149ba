// The whole perception step on a hard bin scene (20 objects): from the depth image and masks to
// the estimates (scale and shape, the free-space rule, Eq. (7) fusion), the height and
// uncertainty maps and the chosen, checked push. One and two estimation threads. Counters: the
// seconds per step of each stage (segment, estimate, maps, choose) and their shares.
//
//   bench_perception_bullet [--benchmark_filter=perception_step_20]

#include <benchmark/benchmark.h>

#include <chrono>

#include "clutterest/explore/explorer.hpp"
#include "clutterest/interaction/feasibility.hpp"
#include "clutterest/interaction/uncertainty_guided.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest/uncertainty/fusion.hpp"
#include "clutterest_app/build_paths.hpp"
#include "clutterest_app/estimators.hpp"
#include "clutterest_bullet/bullet_world.hpp"

using namespace clutterest;

namespace {

using Explorer = InteractiveExplorer<clutterest_app::AnyShape, clutterest_app::AnyScale, RadialExpFusion,
                                     UncertaintyGuidedPush, HeightMapClearance>;

// The demo's scene: hard (20 objects in the 0.35 m bin), seed 1, first view.
const Observation& hard_scene() {
  static const Observation obs = [] {
    bullet::BulletWorld world;
    world.generate(ycb_catalogue(), bullet::ClutterSettings::hard(), 1);
    return world.observe();
  }();
  return obs;
}

const clutterest_app::Estimators& learned() {
  static const clutterest_app::Estimators e = clutterest_app::Estimators::make("learned", CLUTTEREST_DEFAULT_MODEL);
  return e;
}

// The same with the shape refinement's convergence skipping at 0.0025 (BENCHMARKS.md).
const clutterest_app::Estimators& learned_skipping() {
  static const clutterest_app::Estimators e =
      clutterest_app::Estimators::make("learned", CLUTTEREST_DEFAULT_MODEL, 0.0025f);
  return e;
}

// The programs' default estimator (clutterest_app::default_estimator: the union of the prism-guided
// and the paper's refinement, U_shape measured), and its paper part from 4096 proposals.
const clutterest_app::Estimators& union_default() {
  static const clutterest_app::Estimators e =
      clutterest_app::Estimators::make(clutterest_app::default_estimator, CLUTTEREST_DEFAULT_MODEL);
  return e;
}
const clutterest_app::Estimators& union_4096() {
  static const clutterest_app::Estimators e =
      clutterest_app::Estimators::make("union-calibrated-4096", CLUTTEREST_DEFAULT_MODEL);
  return e;
}

void run_perception(benchmark::State& state, const clutterest_app::Estimators& est) {
  const Observation& obs = hard_scene();
  Explorer ex;
  ex.shape.est = ex.scale.est = est;
  ex.settings.threads = static_cast<int>(state.range(0));
  using clock = std::chrono::steady_clock;
  double t_segment = 0, t_estimate = 0, t_maps = 0, t_choose = 0;
  std::size_t objects = 0;
  for (auto _ : state) {
    const auto t0 = clock::now();
    ExplorationStep rec;
    rec.estimates = ex.segment(obs);
    const auto t1 = clock::now();
    std::vector<std::uint64_t> keys(rec.estimates.size());
    for (std::size_t i = 0; i < keys.size(); ++i) keys[i] = i;
    ex.complete(rec.estimates, keys, obs);
    const auto t2 = clock::now();
    ex.map_step(obs, rec);
    const auto t3 = clock::now();
    ex.choose(rec, 0);
    const auto t4 = clock::now();
    benchmark::DoNotOptimize(rec.push);
    objects = rec.estimates.size();
    t_segment += std::chrono::duration<double>(t1 - t0).count();
    t_estimate += std::chrono::duration<double>(t2 - t1).count();
    t_maps += std::chrono::duration<double>(t3 - t2).count();
    t_choose += std::chrono::duration<double>(t4 - t3).count();
  }
  const double n = static_cast<double>(state.iterations());
  const double total = t_segment + t_estimate + t_maps + t_choose;
  state.counters["objects"] = static_cast<double>(objects);
  state.counters["segment_s"] = t_segment / n;
  state.counters["estimate_s"] = t_estimate / n;
  state.counters["maps_s"] = t_maps / n;
  state.counters["choose_s"] = t_choose / n;
  state.counters["estimate_share"] = t_estimate / total;
  state.counters["maps_share"] = t_maps / total;
}
void perception_step_20(benchmark::State& state) { run_perception(state, learned()); }
void perception_step_20_skipping(benchmark::State& state) { run_perception(state, learned_skipping()); }
void perception_step_20_union(benchmark::State& state) { run_perception(state, union_default()); }
void perception_step_20_union_4096(benchmark::State& state) { run_perception(state, union_4096()); }
BENCHMARK(perception_step_20)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(perception_step_20_skipping)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(perception_step_20_union)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(perception_step_20_union_4096)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// The maps alone (step 5: height map, uncertainty map, per-object means) on the same scene's
// estimates, made once; Arg: threads of the height and uncertainty maps. Counters: heights_s, uncertainty_s.
void map_step_20(benchmark::State& state) {
  const Observation& obs = hard_scene();
  Explorer ex;
  ex.shape.est = ex.scale.est = learned();
  ex.settings.threads = static_cast<int>(state.range(0));
  ExplorationStep rec;
  rec.estimates = ex.segment(obs);
  std::vector<std::uint64_t> keys(rec.estimates.size());
  for (std::size_t i = 0; i < keys.size(); ++i) keys[i] = i;
  ex.complete(rec.estimates, keys, obs);
  using clock = std::chrono::steady_clock;
  double t_heights = 0, t_uncertainty = 0;
  const MapBuilder builder{ex.settings.map};
  for (auto _ : state) {
    const auto t0 = clock::now();
    rec.heights = builder.heights(obs, rec.estimates, ex.settings.threads);
    const auto t1 = clock::now();
    rec.uncertainty = builder.uncertainty(rec.estimates, rec.heights, ex.settings.threads);
    const auto t2 = clock::now();
    benchmark::DoNotOptimize(rec.uncertainty.objects.data());
    t_heights += std::chrono::duration<double>(t1 - t0).count();
    t_uncertainty += std::chrono::duration<double>(t2 - t1).count();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["heights_s"] = t_heights / n;
  state.counters["uncertainty_s"] = t_uncertainty / n;
}
BENCHMARK(map_step_20)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
