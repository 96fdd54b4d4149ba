// Running the sweep: one Bullet scene and episode per work item, in parallel, each written at
// once (sweep.hpp).
#include "clutterest_experiment/episode.hpp"  // first: the estimators (policies.hpp)

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>

#include <unistd.h>

#include "clutterest/core/error.hpp"
#include "clutterest/core/parallel.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest/sensing/remembering_segmenter.hpp"
#include "clutterest_app/atomic_file.hpp"
#include "clutterest_app/depth_segmenter.hpp"
#include "clutterest_app/obj_loader.hpp"
#include "clutterest_app/processed_world.hpp"
#include "clutterest_app/segmenting_world.hpp"
#include "clutterest_bullet/bullet_world.hpp"
#include "clutterest_bullet/ur5_reach.hpp"
#include "clutterest_experiment/episode_file.hpp"
#include "clutterest_experiment/sweep.hpp"

namespace clutterest_experiment {

namespace fs = std::filesystem;

namespace {

clutterest::bullet::ClutterSettings clutter_for(const std::string& difficulty) {
  return clutterest::bullet::ClutterSettings::for_difficulty(difficulty);
}

/// The frames an episode sees, whatever produced them (the world itself, its frames processed,
/// or segmented from depth), behind one type, so that the explorer's loop and the episode are
/// compiled once; the truth and the pusher's path come from the Bullet world beneath. With
/// `withhold_pushes`, execute() reports "executed" and does nothing (the rerun without pushes).
class SeenWorld {
 public:
  template <class W>
  SeenWorld(W& seen, clutterest::bullet::BulletWorld& world, bool withhold_pushes)
      : observe_([&seen] { return seen.observe(); }), world_(world), withhold_(withhold_pushes) {
    if constexpr (requires { seen.segment_objects(); })
      segments_ = seen.segment_objects(), scores_ = seen.segment_scores();
  }
  clutterest::Observation observe() { return observe_(); }
  clutterest::PushOutcome execute(const clutterest::Push& push) {
    return withhold_ ? clutterest::PushOutcome{} : world_.execute(push);
  }
  int num_objects() const { return world_.num_objects(); }
  const clutterest::ObjectModel& model(int i) const { return world_.model(i); }
  Pose pose(int i) const { return world_.pose(i); }
  bool off_table(int i) const { return world_.off_table(i); }
  const clutterest::bullet::PushRecord& last_push() const { return world_.last_push(); }
  /// Per view: segment id -> true object id + 1, when the masks were segmented (episode.hpp).
  const std::vector<std::vector<int>>* segment_objects() const { return segments_; }
  const std::vector<clutterest::SegmentationScore>* segment_scores() const { return scores_; }

 private:
  std::function<clutterest::Observation()> observe_;
  clutterest::bullet::BulletWorld& world_;
  bool withhold_ = false;
  const std::vector<std::vector<int>>* segments_ = nullptr;
  const std::vector<clutterest::SegmentationScore>* scores_ = nullptr;
};

/// A progress bar on stderr with the ETA from the items finished in this run.
class Progress {
 public:
  Progress(std::size_t total, bool enabled) : total_(total), enabled_(enabled), tty_(isatty(2) != 0) {}

  void finished(const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++done_;
    if (!enabled_) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double eta = done_ > 0 ? el / static_cast<double>(done_) * static_cast<double>(total_ - done_) : 0.0;
    const int width = 30;
    const int fill = total_ ? static_cast<int>(width * done_ / total_) : width;
    std::string bar(static_cast<std::size_t>(fill), '#');
    bar.resize(static_cast<std::size_t>(width), '.');
    char line[256];
    std::snprintf(line, sizeof line, "[%s] %zu/%zu  elapsed %s  ETA %s  (%s)", bar.c_str(), done_, total_,
                  clock(el).c_str(), clock(eta).c_str(), what.c_str());
    if (tty_) {
      std::fprintf(stderr, "\r%-120s", line);
      if (done_ == total_) std::fprintf(stderr, "\n");
    } else {
      std::fprintf(stderr, "%s\n", line);
    }
    std::fflush(stderr);
  }

  static std::string clock(double s) {
    const long t = static_cast<long>(std::lround(s));
    char b[32];
    if (t >= 3600)
      std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    else
      std::snprintf(b, sizeof b, "%ld:%02ld", t / 60, t % 60);
    return b;
  }

 private:
  std::size_t total_ = 0, done_ = 0;
  bool enabled_ = true, tty_ = false;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

std::vector<clutterest::ObjectModel> load_models(const SweepSettings& s) {
  if (s.objects_dir.empty()) return clutterest::ycb_catalogue();
  std::vector<clutterest::ObjectModel> m = clutterest::load_object_directory(s.objects_dir);
  CLUTTEREST_CHECK(!m.empty(), "no .obj objects in '" + s.objects_dir + "'");
  return m;
}

/// Runs one work item: builds the scene by seed, runs the method, scores every step.
EpisodeFile run_item(const WorkItem& item, const SweepSettings& s, const Estimators& est,
                     const std::vector<clutterest::ObjectModel>& models, const std::string& key) {
  using namespace clutterest::bullet;
  EpisodeFile f;
  f.key = key;
  f.difficulty = item.difficulty;
  f.scene = item.scene;
  f.scene_seed = scene_seed(s.seed, item.difficulty, item.scene);
  ClutterSettings clutter = clutter_for(item.difficulty);
  if (s.num_objects > 0) clutter.num_objects = s.num_objects;
  BulletWorld::Settings ws;
  ws.sensor = sensor_by_name(s.sensor);
  ws.physics.freeze_at_rest = s.freeze_at_rest;
  BulletWorld world(ws);
  const double c0 = clutterest_app::thread_cpu_seconds();
  const SceneReport scene = world.generate(models, clutter, f.scene_seed);
  f.scene_settled = scene.settled;
  f.scene_off_table = scene.objects_off_table;
  f.scene_seconds = scene.wall_seconds;
  f.scene_cpu_seconds = clutterest_app::thread_cpu_seconds() - c0;  // this thread only

  Explorer ex{clutterest_app::TrackingRegistration()};
  ex.screening = clutterest_app::TrackingRegistration::screening();  // pass 2's coarse screening (docs/memory.md)
  ex.memory.tracking.screening_voxel = clutterest::kScreeningVoxel;
  ex.memory.enabled = uses_memory(item.method);
  // Accumulate finer than the camera's pixel spacing (2 mm at the table): 3 mm voxels average
  // the first view's edge points inward and cost the estimator about 1 mm of CD at step 0.
  ex.memory.tracking.accumulation.voxel = s.memory_voxel;
  ex.memory.tracking.accumulation.max_points = 16384;
  ex.shape.est = est;
  ex.scale.est = est;
  if (s.reuse_estimates) ex.shape.cache = ex.scale.cache = std::make_shared<EstimateCache>();
  ex.strategy = make_strategy(item.method);
  ex.checker = make_checker(s.checker, world.settings().arm.base.translation().head<2>().cast<float>(), s.dead_radius);
  ex.checker.reach.set(world.reach_check());
  // A noisy camera's lost pixels are not obstacles, nor its table noise (as in ur5_push_loop).
  clutterest_app::adapt_to_sensor(ex.checker, ws.sensor, world.settings().camera.camera_to_world.translation().z());
  ex.fusion = clutterest_app::make_fusion(s.fusion);
  ex.settings.budget.per_object = s.per_object;
  ex.settings.budget.total = item.method == "baseline" ? 0 : s.total;
  ex.settings.budget.threshold = item.threshold;
  ex.settings.threads = 1;
  ex.settings.seed = clutterest::derive_seed(f.scene_seed, 1);  // the same for every method
  ex.settings.keep_maps = false;
  ex.settings.extend_hidden = s.hidden_extent;
  ex.settings.support.enabled = s.support;
  EpisodeSettings es;
  es.truth_points = s.truth_points;
  es.truth_seed = clutterest::derive_seed(f.scene_seed, 2);
  es.rule = threshold_rule(ex.strategy);
  if (s.viewer) {
    ex.settings.keep_maps = true;  // the map plane; nothing else reads them
    char name[160];
    std::snprintf(name, sizeof name, "%s_scene_%03d_%s.html", item.difficulty.c_str(), item.scene,
                  fs::path(item.path(s.out)).stem().string().c_str());
    es.viewer_dir = (fs::path(s.out) / "viewer").string();
    es.viewer_name = name;
    es.viewer_title = "run_experiment: " + item.difficulty + " scene " + std::to_string(item.scene) + ", " +
                      fs::path(item.path(s.out)).stem().string() + ", " + s.estimator;
  }
  // The separation bound: every object alone at its starting pose (a cache-free copy, so that
  // step 0 does not depend on it).
  std::vector<double> iso, iso_sq;
  if (s.isolated) {
    Explorer alone = ex;
    alone.shape.cache.reset();
    alone.scale.cache.reset();
    isolated_scores(
        world, world.settings().camera, [&](const clutterest::Observation& o) { return alone.estimate(o, 100000); }, es,
        iso, iso_sq);
  }
  // What the explorer sees: the world's frames, with --segmentation auto or remembering the segmenter's masks
  // instead of the renderer's, completed and smoothed inside them (depth_processing); a fresh
  // wrapper per run, so that each keeps its own views' segment maps.
  const clutterest::DepthProcessing processing = depth_processing(s);
  const auto seen = [&](const Explorer& explorer, bool withhold_pushes, const std::string& method) {
    const auto episode = [&](auto& frames) {
      SeenWorld w(frames, world, withhold_pushes);
      return run_episode(explorer, w, es, method);
    };
    const auto segmented = [&](auto segmenter) {
      clutterest_app::SegmentingWorld<BulletWorld, decltype(segmenter)> w{world, std::move(segmenter)};
      w.processing = processing;
      return episode(w);
    };
    if (s.segmentation == "auto") return segmented(clutterest_app::PclSegmenter{});
    if (s.segmentation == "remembering")
      return segmented(clutterest::RememberingSegmenter<clutterest_app::PclSegmenter>{});
    clutterest_app::ProcessedWorld<BulletWorld> w{world, processing};  // empty processing: the frames as rendered
    return episode(w);
  };
  // Rerun without pushes (before the episode moves anything): one more step with the push
  // withheld, no cache. Every object is seeded by its track, so with exact depth the estimates
  // must repeat exactly: better rate 0 against the episode's step 0 (a noisy sensor's second
  // frame has new noise: then it measures that noise's effect).
  std::optional<EpisodeRecord> rerun;
  const std::uint64_t first_frame = world.frames_observed();
  if (item.rerun) {
    Explorer again = ex;
    again.shape.cache.reset();
    again.scale.cache.reset();
    again.strategy = make_strategy("guided");
    again.settings.budget.total = 1;
    again.settings.budget.threshold = 0.0f;
    rerun = seen(again, true, "rerun");
    world.rewind_frames(first_frame);  // the episode sees the frames (and sensor noise) every method sees
  }
  f.record = seen(ex, false, item.method);
  if (rerun) {
    std::vector<double> b, a;
    double worst = 0.0;
    const StepRecord& last = rerun->steps.back();
    for (std::size_t k = 0; k < f.record.steps.front().objects.size(); ++k) {
      if (!f.record.evaluated[k]) continue;
      b.push_back(f.record.steps.front().objects[k].cd);
      a.push_back(last.objects[k].cd);
      worst = std::max(worst, std::abs(a.back() - b.back()));
    }
    f.rerun_better_rate = b.empty() ? 0.0 : clutterest::better_rate(b, a, es.better_tolerance);
    f.rerun_max_cd_change = worst;
  }
  f.record.isolated_cd = std::move(iso);
  f.record.isolated_cd_sq = std::move(iso_sq);
  if (ex.shape.cache) {
    const EstimateCache::Stats st = ex.shape.cache->stats();
    f.estimated = st.shape_misses;
    f.reused = st.shape_hits;
  }
  return f;
}

/// Writes <out>/config.json (or checks that an existing one has the same run configuration).
void write_config(const SweepSettings& s, const json& cfg) {
  fs::create_directories(s.out);
  const std::string path = (fs::path(s.out) / "config.json").string();
  json j;
  j["run"] = cfg;
  j["key"] = fnv1a_hex(cfg.dump());
  j["thresholds"] = s.sorted_thresholds();
  j["difficulties"] = s.difficulties;
  j["methods"] = s.methods;
  j["scenes"] = s.scenes;
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) {
    const json old = clutterest_app::read_json_file(path);
    CLUTTEREST_CHECK(old.value("key", "") == j["key"].get<std::string>(),
                     "output directory '" + s.out + "' holds a sweep with another run configuration (" +
                         old["run"].dump() + "); use another --out");
  }
  clutterest_app::write_text_atomic(path, j.dump(2) + "\n");
}

}  // namespace

RunSummary run_sweep(const SweepSettings& s) {
  s.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const json cfg = run_config(s);
  const std::string key = fnv1a_hex(cfg.dump());
  write_config(s, cfg);
  const std::vector<clutterest::ObjectModel> models = load_models(s);
  std::vector<clutterest::TriangleMesh> catalogue;  // what "known" fits: the scenes' own objects
  for (const clutterest::ObjectModel& m : models) catalogue.push_back(m.mesh);
  const Estimators est = Estimators::make(s.estimator, s.model, 0.0f, std::move(catalogue));

  const std::vector<WorkItem> all = work_items(s);
  std::vector<WorkItem> todo;
  RunSummary sum;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (static_cast<int>(i % static_cast<std::size_t>(s.shard_count)) != s.shard_index) continue;
    ++sum.items;
    if (episode_done(all[i].path(s.out), key)) {
      ++sum.skipped;
      continue;
    }
    todo.push_back(all[i]);
  }
  Progress progress(todo.size(), s.progress);
  clutterest::parallel_for(todo.size(), s.threads, [&](std::size_t i) {
    const WorkItem& it = todo[i];
    const EpisodeFile f = run_item(it, s, est, models, key);
    const std::string path = it.path(s.out);
    fs::create_directories(fs::path(path).parent_path());
    clutterest_app::write_text_atomic(path, to_json(f).dump() + "\n");
    char what[160];
    std::snprintf(what, sizeof what, "%s scene %d %s: %zu pushes, %.0f s, %.0f s CPU", it.difficulty.c_str(), it.scene,
                  it.method.c_str(), f.record.steps.size() - 1, f.record.wall_seconds,
                  f.record.cpu_seconds + f.scene_cpu_seconds);
    progress.finished(what);
  });
  sum.ran = todo.size();
  sum.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

}  // namespace clutterest_experiment
