#pragma once
// A small synthetic episode for the viewer's tests (tests/app/viewer_test.cpp and the browser
// test tests/browser/viewer_browser.cpp): boxes on a row, each with one uniform uncertainty,
// pushed along +x one after the other.

#include <cmath>
#include <vector>

#include "clutterest/geometry/sampling.hpp"
#include "clutterest/objects/primitives.hpp"
#include "clutterest_app/viewer.hpp"

namespace viewer_fixture {

using namespace clutterest;

/// Uncertainty of object k (all its points): distinct colours per object.
inline float object_u(int k) { return 0.1f + 0.4f * static_cast<float>(k % 3); }

struct Episode {
  std::vector<ExplorationStep> steps;
  std::vector<clutterest_app::ViewerObject> objects;
  std::vector<std::vector<Pose>> poses;
  std::vector<std::vector<Vec3>> paths;
  std::vector<std::vector<double>> visible;

  clutterest_app::ViewerEpisode view() const {
    clutterest_app::ViewerEpisode e;
    e.title = "viewer fixture";
    e.steps = steps;
    e.objects = objects;
    e.poses = poses;
    e.paths = paths;
    e.visible = visible;
    return e;
  }
};

inline Episode make_episode(int n_objects = 3, int n_steps = 3, int points = 800) {
  Episode ep;
  const Vec3 size(0.06f, 0.05f, 0.08f);
  const TriangleMesh box = make_box(size);  // centred at the origin
  for (int k = 0; k < n_objects; ++k)
    ep.objects.push_back({k, "box_" + std::to_string(k), box, 0.004 + 0.001 * k, 0.003 + 0.001 * k});
  std::vector<Vec3> centre;
  for (int k = 0; k < n_objects; ++k)
    centre.emplace_back(-0.2f + 0.12f * static_cast<float>(k), 0.05f, 0.5f * size.z());
  for (int s = 0; s < n_steps; ++s) {
    ExplorationStep st;
    st.index = s;
    UncertaintyMap& m = st.uncertainty;
    m.uncertainty = Image<float>(m.grid.width, m.grid.height, 0.0f);
    m.owner = Image<std::uint16_t>(m.grid.width, m.grid.height, 0);
    std::vector<Pose> poses;
    for (int k = 0; k < n_objects; ++k) {
      Pose pose = Pose::Identity();
      pose.translation() = centre[static_cast<std::size_t>(k)];
      poses.push_back(pose);
      ObjectEstimate e;
      e.instance = k + 1;
      e.shape.points = sample_surface(transformed(box, pose), points, 11 + static_cast<std::uint64_t>(k));
      e.shape.uncertainty = Scalars::Constant(points, object_u(k));
      e.fused = e.shape.uncertainty;
      std::vector<int> top;
      for (Eigen::Index i = 0; i < e.shape.points.cols(); ++i)
        if (e.shape.points(2, i) > size.z() - 1e-4f) top.push_back(static_cast<int>(i));
      e.partial.resize(3, static_cast<Eigen::Index>(top.size()));
      for (std::size_t i = 0; i < top.size(); ++i)
        e.partial.col(static_cast<Eigen::Index>(i)) = e.shape.points.col(top[i]);
      e.hidden = e.shape.points.leftCols(20);
      e.hidden.row(1).array() += size.y();
      e.hidden_fused = Scalars::Ones(20);
      st.estimates.push_back(e);
      st.object_uncertainty.push_back(object_u(k));
      st.tracks.push_back(k);
      // Its footprint in the map.
      const Vec3& c = centre[static_cast<std::size_t>(k)];
      for (int v = 0; v < m.grid.height; ++v)
        for (int u = 0; u < m.grid.width; ++u) {
          const float x = m.grid.x_min + (static_cast<float>(u) + 0.5f) * m.grid.resolution;
          const float y = m.grid.y_max - (static_cast<float>(v) + 0.5f) * m.grid.resolution;
          if (std::abs(x - c.x()) <= 0.5f * size.x() && std::abs(y - c.y()) <= 0.5f * size.y()) {
            m.uncertainty(u, v) = object_u(k);
            m.owner(u, v) = static_cast<std::uint16_t>(k + 1);
          }
        }
    }
    ep.poses.push_back(poses);
    ep.visible.push_back(std::vector<double>(static_cast<std::size_t>(n_objects), 0.5));
    std::vector<Vec3> path;
    if (s + 1 < n_steps) {
      const int k = s % n_objects;
      Push p;
      p.object = k;
      p.start = centre[static_cast<std::size_t>(k)] - Vec3(0.06f, 0.0f, 0.02f);
      p.distance = 0.1f;
      st.push = p;
      st.outcome = PushOutcome{};
      for (int i = 0; i <= 4; ++i)
        path.push_back(p.start + Vec3(0.02f * static_cast<float>(i), 0.004f * static_cast<float>(i), 0.0f));
      centre[static_cast<std::size_t>(k)].x() += 0.05f;
    } else {
      st.stop = StopReason::total_budget;
    }
    ep.paths.push_back(path);
    ep.steps.push_back(std::move(st));
  }
  return ep;
}

}  // namespace viewer_fixture
