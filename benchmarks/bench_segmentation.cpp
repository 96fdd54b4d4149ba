// Instance segmentation from depth alone (pcl/segmentation.hpp) on one 500 x 500 frame of a hard
// bin scene (20 objects in the 0.35 m bin, seed 1), one thread. Counters: objects found, table
// found. The whole call: back-projection, RANSAC table, normals, region growing, LCCP, cleanup.
// depth_only_frame/{pcl,remembering}: what the loop does to each frame of the realistic sensor
// before estimation, at the loop's 640 x 640: segmentation (PclDepthSegmenter, or the
// RememberingSegmenter around it, fed the scene's two frames in turn so that it always has a
// previous one), then the completion and the 4 px filter inside the segments
// (DepthProcessing::for_sensor(noisy, -1, complete, segmented)). One thread.
//
//   bench_segmentation [--benchmark_filter=segment_hard_500|depth_only_frame]

#include <benchmark/benchmark.h>

#include "clutterest/objects/catalogue.hpp"
#include "clutterest/pcl/segmentation.hpp"
#include "clutterest/sensing/depth_processing.hpp"
#include "clutterest/sensing/remembering_segmenter.hpp"
#include "clutterest_bullet/bullet_world.hpp"

using namespace clutterest;

namespace {

// The default top-down camera's field (1.07 m at the table) at 500 x 500 pixels.
const Observation& hard_frame_500() {
  static const Observation obs = [] {
    bullet::WorldSettings settings;
    settings.with_arm = false;
    settings.camera.intrinsics = {500, 500, 468.75f, 468.75f, 249.5f, 249.5f};
    bullet::BulletWorld world(settings);
    world.generate(ycb_catalogue(), bullet::ClutterSettings::hard(), 1);
    return world.observe();
  }();
  return obs;
}

void segment_hard_500(benchmark::State& state) {
  const Observation& obs = hard_frame_500();
  const PclDepthSegmenter segmenter;
  DepthSegmentation r;
  for (auto _ : state) {
    r = segmenter.segment(obs);
    benchmark::DoNotOptimize(r.mask.data.data());
  }
  state.counters["objects"] = r.objects;
  state.counters["table_found"] = r.table_found ? 1 : 0;
}
BENCHMARK(segment_hard_500)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// Two frames of the hard scene of seed 1 with the realistic sensor (its noise differs per frame).
const std::vector<Observation>& realistic_frames_640() {
  static const std::vector<Observation> frames = [] {
    bullet::WorldSettings settings;
    settings.with_arm = false;
    settings.sensor = bullet::sensor_by_name("realistic");
    bullet::BulletWorld world(settings);
    world.generate(ycb_catalogue(), bullet::ClutterSettings::hard(), 1);
    std::vector<Observation> f;
    f.push_back(world.observe());
    f.push_back(world.observe());
    return f;
  }();
  return frames;
}

template <class Segment>
void depth_only(benchmark::State& state, Segment segment) {
  const std::vector<Observation>& frames = realistic_frames_640();
  const DepthProcessing processing = DepthProcessing::for_sensor(true, -1, true, true);
  std::size_t k = 0;
  int segments = 0;
  for (auto _ : state) {
    Observation obs = frames[k++ % frames.size()];
    obs.mask = segment(obs);
    processing.apply(obs);
    benchmark::DoNotOptimize(obs.depth.data.data());
    int n = 0;
    for (std::uint16_t id : obs.mask.data) n = std::max<int>(n, id);
    segments = n;
  }
  state.counters["max_id"] = segments;
}

void depth_only_frame_pcl(benchmark::State& state) {
  const PclDepthSegmenter segmenter;
  depth_only(state, [&](const Observation& o) { return segmenter(o); });
}
BENCHMARK(depth_only_frame_pcl)->Name("depth_only_frame/pcl")->Unit(benchmark::kMillisecond)->MinTime(2.0);

void depth_only_frame_remembering(benchmark::State& state) {
  RememberingSegmenter<PclDepthSegmenter> segmenter;
  segmenter(realistic_frames_640().back());  // it has a previous frame from the first call on
  depth_only(state, [&](const Observation& o) { return segmenter(o); });
}
BENCHMARK(depth_only_frame_remembering)
    ->Name("depth_only_frame/remembering")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
