// bullet_scene: builds a cluttered scene by seed, renders one frame, prints how occluded the
// objects are (eval/occlusion.hpp), executes one push with the simulated UR5 and prints the object
// poses before and after (a debugging aid). With --scenes K it only builds K scenes (seeds S ..
// S + K - 1) and prints their occlusion statistics: how the bin sizes were chosen.
//
//   bullet_scene [--difficulty easy|normal|hard|challenging|sparse|corner] [--num-objects N]
//                [--region M] [--wall-speed V] [--seed S] [--scenes K] [--push x y z dx dy] [--objects DIR]
//                [--sensor exact|realistic] [--depth-png FILE]
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "clutterest/eval/occlusion.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest_bullet/bullet_world.hpp"
#include "clutterest_app/cli.hpp"
#include "clutterest_app/draw.hpp"
#include "clutterest_app/png.hpp"
#include "clutterest_app/obj_loader.hpp"

using namespace clutterest;
using namespace clutterest::bullet;

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void print_poses(const BulletWorld& world, const std::vector<ObjectModel>& models, const SceneReport& scene) {
  for (int i = 0; i < world.num_objects(); ++i) {
    const Pose p = world.pose(i);
    const Vec3 t = p.translation();
    const float yaw = std::atan2(p.linear()(1, 0), p.linear()(0, 0));
    std::printf("  %2d %-16s  x %+.3f  y %+.3f  z %.3f  yaw %+.2f  up.z %+.2f%s\n", i,
                models[static_cast<std::size_t>(scene.model_indices[static_cast<std::size_t>(i)])].name.c_str(), t.x(),
                t.y(), t.z(), yaw, p.linear()(2, 2), world.off_table(i) ? "  OFF TABLE" : "");
  }
}

/// Visible fraction of every object on the table in `obs` (off-table objects: NaN).
std::vector<double> visibility(const BulletWorld& world, const Observation& obs) {
  std::vector<TriangleMesh> meshes = world.world_meshes();
  for (int i = 0; i < world.num_objects(); ++i) {
    if (world.off_table(i)) meshes[static_cast<std::size_t>(i)] = TriangleMesh{};
  }
  return visible_fractions(obs.camera, meshes, obs.mask);
}

/// The depth from 0.75 m (near) to 1 m (the table) through the colormap, no return in black.
void write_depth_png(const std::string& path, const DepthImage& depth) {
  Image<float> d = depth;
  for (float& x : d.data) {
    if (!(x > 0.0f)) x = std::nanf("");
  }
  clutterest_app::write_png_rgb(path, clutterest_app::colorize(d, 0.75f, 1.0f));
}

}  // namespace

namespace {
int run(int argc, char** argv) {
  CLI::App app{"Build a Bullet clutter scene by seed, execute one UR5 push, print poses"};
  int n = 0;
  double region = 0.0;
  double wall_speed = -1.0;
  std::uint64_t seed = 1;
  int scenes = 0;
  std::string difficulty = "hard";
  std::vector<float> push_args;
  std::string objects_dir;
  std::string sensor = "exact";
  std::string depth_png;
  app.add_option("--difficulty", difficulty,
                 "easy, normal, hard, challenging, corner (bin drops; corner keeps two walls) or sparse (spread)")
      ->check(CLI::IsMember(clutterest::bullet::ClutterSettings::difficulties()))
      ->capture_default_str();
  app.add_option("--num-objects", n, "number of objects (0: the difficulty's)")->check(CLI::NonNegativeNumber);
  app.add_option("--scenes", scenes, "only build this many scenes and print their occlusion statistics")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--objects", objects_dir, "directory of .obj objects instead of the YCB catalogue")
      ->check(CLI::ExistingDirectory);
  app.add_option("--region", region, "side of the bin or of the spread region, metres (0: the difficulty's)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--wall-speed", wall_speed,
                 "m/s: sink the bin walls at this speed (0: remove at once; default: the difficulty's)");
  app.add_option("--seed", seed, "scene seed");
  app.add_option("--push", push_args, "push: x y z dx dy (world, metres); default: at the heap centre")->expected(5);
  app.add_option("--sensor", sensor, "depth sensor: exact or realistic (D435-like, docs/sensor.md)")
      ->check(CLI::IsMember({"exact", "realistic"}))
      ->capture_default_str();
  app.add_option("--depth-png", depth_png, "write the first frame's depth (0.75 - 1 m, colormap) to this PNG");
  bool no_freeze = false;
  clutterest_app::add_physics_flag(app, no_freeze);
  if (!clutterest_app::parse_args(app, argc, argv)) return 0;

  try {
    const std::vector<ObjectModel> models =
        objects_dir.empty() ? ycb_catalogue() : clutterest::load_object_directory(objects_dir);
    ClutterSettings clutter = ClutterSettings::for_difficulty(difficulty);
    if (n > 0) clutter.num_objects = n;
    if (region > 0.0) clutter.region = region;
    if (wall_speed >= 0.0) clutter.wall_lowering_speed = wall_speed;
    BulletWorld::Settings settings;
    settings.sensor = sensor_by_name(sensor);
    settings.physics.freeze_at_rest = !no_freeze;
    BulletWorld world(settings);
    if (scenes > 0) {
      std::vector<double> all;
      for (int k = 0; k < scenes; ++k) {
        const SceneReport r = world.generate(models, clutter, seed + static_cast<std::uint64_t>(k));
        const std::vector<double> f = visibility(world, world.observe());
        const OcclusionSummary s = summarize_visibility(f, 0.25);
        all.insert(all.end(), f.begin(), f.end());
        std::printf("scene %llu: %d objects, %d off the table, %s; mean visible fraction %.3f, %.0f %% below 0.25\n",
                    static_cast<unsigned long long>(seed + static_cast<std::uint64_t>(k)), world.num_objects(),
                    r.objects_off_table, r.settled ? "settled" : "NOT settled", s.mean, 100.0 * s.share_below);
      }
      const OcclusionSummary s = summarize_visibility(all, 0.25);
      std::printf(
          "%s, %d objects, region %.3f m, %d scenes: mean visible fraction %.3f, %.1f %% of %zu objects below 0.25\n",
          difficulty.c_str(), clutter.num_objects, clutter.region, scenes, s.mean, 100.0 * s.share_below, s.objects);
      return 0;
    }
    const SceneReport scene = world.generate(models, clutter, seed);
    std::printf(
        "scene: %d objects, region %.2f m, seed %llu: %s in %d steps (%.2f s simulated), %.2f s wall (%.2f s CPU), "
        "%d drops unsettled, %d off the table%s%s\n",
        clutter.num_objects, clutter.region, static_cast<unsigned long long>(seed),
        scene.settled ? "settled" : "NOT settled", scene.steps, scene.steps * world.settings().physics.time_step,
        scene.wall_seconds, scene.cpu_seconds, scene.drops_unsettled, scene.objects_off_table,
        scene.message.empty() ? "" : ": ", scene.message.c_str());
    print_poses(world, models, scene);

    auto t0 = std::chrono::steady_clock::now();
    const Observation obs = world.observe();
    std::printf("observe: %d x %d frame in %.1f ms\n", obs.depth.width, obs.depth.height, ms_since(t0));
    if (!depth_png.empty()) write_depth_png(depth_png, obs.depth);
    const OcclusionSummary vis = summarize_visibility(visibility(world, obs), 0.25);
    std::printf("occlusion: mean visible fraction %.3f, %.0f %% of the objects below 0.25\n", vis.mean,
                100.0 * vis.share_below);

    Push push;
    if (push_args.size() == 5) {
      push.start = Vec3(push_args[0], push_args[1], push_args[2]);
      push.direction = Vec3(push_args[3], push_args[4], 0.0f).normalized();
    } else {
      // Default: from 0.1 m left of the heap's first object towards it.
      const std::vector<int> on = world.on_table();
      const Vec3 c = on.empty() ? Vec3(Vec3::Zero()) : Vec3(world.pose(on.front()).translation());
      push.start = Vec3(c.x() - 0.1f, c.y(), 0.02f);
      push.direction = Vec3::UnitX();
    }
    const PushOutcome out = world.execute(push);
    const PushRecord& rec = world.last_push();
    std::printf(
        "push from (%.3f, %.3f, %.3f) along (%.2f, %.2f): %s%s%s; swept from (%.3f, %.3f) to (%.3f, %.3f), "
        "%d backoffs, %d steps (%.2f s simulated), %.2f s wall (%.2f s CPU), %d off the table\n",
        push.start.x(), push.start.y(), push.start.z(), push.direction.x(), push.direction.y(), to_string(out.status),
        out.message.empty() ? "" : ": ", out.message.c_str(), rec.start.x(), rec.start.y(), rec.end.x(), rec.end.y(),
        rec.backoffs, rec.steps, rec.steps * world.settings().physics.time_step, rec.wall_seconds, rec.cpu_seconds,
        out.objects_off_table);
    print_poses(world, models, scene);
    t0 = std::chrono::steady_clock::now();
    world.observe();
    std::printf("observe: %.1f ms\n", ms_since(t0));
  } catch (const Error& e) {
    std::fprintf(stderr, "bullet_scene: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
}  // namespace

// Parse errors and anything that escapes: one line on stderr, non-zero exit (clutterest_app/cli.hpp).
int main(int argc, char** argv) { return clutterest_app::run_main(argc, argv, run); }
