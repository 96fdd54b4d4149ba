// Rasteriser speed: 20 objects of ~1000 triangles (and a catalogue heap) rendered by the default
// top-down camera at 640 x 640 on one core. See benchmarks/BENCHMARKS.md, "## Rendering".
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "clutterest/core/random.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest/sensing/rasterizer.hpp"

using namespace clutterest;

namespace {

// 20 spheres of 960 triangles (32 x 16) on a 5 x 4 grid, touching their neighbours' bounding boxes.
std::vector<TriangleMesh> sphere_grid() {
  std::vector<TriangleMesh> meshes;
  const TriangleMesh s = make_sphere(0.04f, 32, 16);
  for (int i = 0; i < 20; ++i) {
    meshes.push_back(translated(s, Vec3(-0.2f + 0.1f * (i % 5), -0.15f + 0.1f * (i / 5), 0.04f)));
  }
  return meshes;
}

// 20 catalogue objects (cycled) at random positions and yaws over a 0.5 m square.
std::vector<TriangleMesh> catalogue_heap() {
  const auto objects = ycb_catalogue();
  Rng rng(1);
  std::vector<TriangleMesh> meshes;
  for (int i = 0; i < 20; ++i) {
    const ObjectModel& o = objects[static_cast<std::size_t>(i) % objects.size()];
    const float half_height = 0.5f * bounds(o.mesh).sizes().z();
    const Pose pose = pose_from_xyz_yaw(
        Vec3(static_cast<float>(rng.uniform(-0.25, 0.25)), static_cast<float>(rng.uniform(-0.25, 0.25)), half_height),
        static_cast<float>(rng.uniform(-3.14, 3.14)));
    meshes.push_back(transformed(o.mesh, pose));
  }
  return meshes;
}

// Renders into one reused frame (as a camera loop does) or, with `fresh`, into a new frame each
// time (allocation and first-touch page faults included).
void run(benchmark::State& state, const std::vector<TriangleMesh>& meshes, bool fresh = false) {
  const Camera cam = Camera::top_down();
  long triangles = 0;
  for (const auto& m : meshes) triangles += m.num_faces();
  RenderedFrame f;
  for (auto _ : state) {
    if (fresh) {
      RenderedFrame g = render(cam, meshes);
      benchmark::DoNotOptimize(g.depth.data.data());
    } else {
      render_into(f, cam, meshes);
      benchmark::DoNotOptimize(f.depth.data.data());
    }
  }
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Render20Spheres640(benchmark::State& state) { run(state, sphere_grid()); }
void BM_Render20CatalogueObjects640(benchmark::State& state) { run(state, catalogue_heap()); }
void BM_Render20CatalogueObjects640Fresh(benchmark::State& state) { run(state, catalogue_heap(), true); }
void BM_RenderTableOnly640(benchmark::State& state) { run(state, {}); }

void BM_AddDepthNoise640(benchmark::State& state) {
  DepthImage d(640, 640, 1.0f);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    add_depth_noise(d, 0.001f, ++seed);
    benchmark::DoNotOptimize(d.data.data());
  }
}

}  // namespace

BENCHMARK(BM_Render20Spheres640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render20CatalogueObjects640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render20CatalogueObjects640Fresh)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderTableOnly640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AddDepthNoise640)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
