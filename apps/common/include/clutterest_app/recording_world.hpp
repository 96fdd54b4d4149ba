#pragma once
// RecordingWorld: a GroundTruthWorld (explore/world.hpp) seen by the explorer through a recorder
// that snapshots, at every observe(), what scoring a run needs: every object's pose, whether it
// has left the table and its visible fraction in that frame (eval/occlusion.hpp); optionally the
// colour image; and the thread CPU time spent rendering and pushing.

#include <cstdint>
#include <ctime>
#include <limits>
#include <utility>
#include <vector>

#include "clutterest/core/timing.hpp"
#include "clutterest/eval/occlusion.hpp"
#include "clutterest/explore/world.hpp"
#include "clutterest/geometry/mesh.hpp"

namespace clutterest_app {

using clutterest::thread_cpu_seconds;  // core/timing.hpp: an episode runs on one thread

template <clutterest::GroundTruthWorld W>
struct RecordingWorld {
  explicit RecordingWorld(W& w) : world(w) {}
  W& world;
  bool measure_visibility = true;  ///< else `visible` holds NaN
  bool keep_colors = false;
  std::vector<std::vector<clutterest::Pose>> poses;  ///< per observation, per object
  std::vector<std::vector<std::uint8_t>> off;        ///< per observation, per object: off the table
  std::vector<std::vector<double>> visible;          ///< per observation, per object
  std::vector<clutterest::ColorImage> colors;        ///< per observation, when keep_colors
  std::vector<int> pushed_off;                       ///< per push: objects it pushed off the table
  double observe_seconds = 0.0, execute_seconds = 0.0;

  clutterest::Observation observe() {
    const int n = world.num_objects();
    std::vector<clutterest::Pose> p(static_cast<std::size_t>(n));
    std::vector<std::uint8_t> o(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      p[static_cast<std::size_t>(k)] = world.pose(k);
      o[static_cast<std::size_t>(k)] = world.off_table(k) ? 1 : 0;
    }
    poses.push_back(std::move(p));
    off.push_back(std::move(o));
    const double t0 = thread_cpu_seconds();
    clutterest::Observation obs = world.observe();
    observe_seconds += thread_cpu_seconds() - t0;
    std::vector<double> vis(static_cast<std::size_t>(n), std::numeric_limits<double>::quiet_NaN());
    if (measure_visibility) vis = clutterest::visible_fractions(obs.camera, meshes(poses.size() - 1), obs.mask);
    visible.push_back(std::move(vis));
    if (keep_colors) colors.push_back(obs.color);
    return obs;
  }

  clutterest::PushOutcome execute(const clutterest::Push& push) {
    const double t0 = thread_cpu_seconds();
    clutterest::PushOutcome out = world.execute(push);
    execute_seconds += thread_cpu_seconds() - t0;
    pushed_off.push_back(out.objects_off_table);
    return out;
  }

  /// The objects' meshes where they lay at observation `s` (empty for objects off the table).
  std::vector<clutterest::TriangleMesh> meshes(std::size_t s) const {
    CLUTTEREST_CHECK(s < poses.size(), "RecordingWorld: no observation " + std::to_string(s));
    std::vector<clutterest::TriangleMesh> out(poses[s].size());
    for (std::size_t k = 0; k < out.size(); ++k)
      if (!off[s][k]) out[k] = clutterest::transformed(world.model(static_cast<int>(k)).mesh, poses[s][k]);
    return out;
  }
};

}  // namespace clutterest_app
