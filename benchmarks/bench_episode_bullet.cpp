// The physics of an episode, without the estimation: a challenging bin scene (0.30 m bin) of 20 or
// 50 catalogue objects built by seed, then six UR5 pushes towards the heap's centre from six
// directions (golden-angle steps), each from 3 cm outside the heap's edge, 3 cm above the table,
// 0.15 m long. Two scenes per run (seeds
// 31337 and 31338). Counters: CPU seconds of the scene and per push, simulated steps per push.
// episode_physics: objects at rest frozen (PhysicsSettings::freeze_at_rest, the default);
// episode_physics_islands: Bullet's islands alone (the physics of scenes before 2026-12-24).
//
//   bench_episode_bullet [--benchmark_filter=episode_physics/]

#include <benchmark/benchmark.h>

#include <cmath>

#include "clutterest/core/timing.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest_bullet/bullet_world.hpp"

using namespace clutterest;

namespace {

void run_episode(benchmark::State& state, bool freeze) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<ObjectModel> models = ycb_catalogue();
  bullet::ClutterSettings clutter = bullet::ClutterSettings::challenging();
  clutter.num_objects = n;
  bullet::BulletWorld::Settings ws;
  ws.physics.freeze_at_rest = freeze;
  double scene_cpu = 0, push_cpu = 0;
  long long push_steps = 0;
  int pushes = 0, scenes = 0, executed = 0;
  for (auto _ : state) {
    for (const std::uint64_t seed : {31337ull, 31338ull}) {
      bullet::BulletWorld world(ws);
      const double c0 = thread_cpu_seconds();
      world.generate(models, clutter, seed);
      scene_cpu += thread_cpu_seconds() - c0;
      ++scenes;
      for (int j = 0; j < 6; ++j) {
        Vec3 centre = Vec3::Zero();
        const std::vector<int> on = world.on_table();
        for (int i : on) centre += world.pose(i).translation();
        centre /= static_cast<float>(std::max<std::size_t>(on.size(), 1));
        centre.z() = 0.0f;
        const float a = 2.39996323f * static_cast<float>(j);
        Push p;
        p.direction = Vec3(std::cos(a), std::sin(a), 0.0f);
        float behind = 0.0f;  // from the heap's edge along -direction, 3 cm out
        for (int i : on) {
          Vec3 d = centre - world.pose(i).translation();
          d.z() = 0.0f;
          behind = std::max(behind, d.dot(p.direction));
        }
        p.start = centre - (behind + 0.03f) * p.direction;
        p.start.z() = 0.03f;
        p.distance = 0.15f;
        const double c1 = thread_cpu_seconds();
        const PushOutcome out = world.execute(p);
        push_cpu += thread_cpu_seconds() - c1;
        push_steps += world.last_push().steps;
        executed += out.status == PushStatus::executed ? 1 : 0;
        ++pushes;
      }
    }
  }
  state.counters["objects"] = n;
  state.counters["scene_cpu_s"] = scene_cpu / scenes;
  state.counters["push_cpu_s"] = push_cpu / pushes;
  state.counters["steps_per_push"] = static_cast<double>(push_steps) / pushes;
  state.counters["executed"] = static_cast<double>(executed) / pushes;
  state.counters["episode_cpu_s"] = (scene_cpu + push_cpu) / scenes;
}

void episode_physics(benchmark::State& state) { run_episode(state, true); }
void episode_physics_islands(benchmark::State& state) { run_episode(state, false); }
BENCHMARK(episode_physics)->Arg(20)->Arg(50)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(episode_physics_islands)->Arg(20)->Arg(50)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
