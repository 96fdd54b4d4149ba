#pragma once
// PushFeasibility: collision-checked pushes with FCL (the only header family that includes FCL;
// link clutterest::fcl). Satisfies PushChecker (interaction/feasibility.hpp).
//
// The scene is a set of vertical columns (FCL boxes on a `cell` grid) built from either the
// observed height map or the estimated shapes (per cell, the highest completed point), plus the
// table (a box whose top is z = 0). The fingertip is a capsule (or a box) of `tip_radius`:
//  - descent: the tip moves straight down from `approach_height` to the push height; its swept
//    volume is one vertical capsule (box) from the push height up to approach_height +
//    tip_length. If it hits anything, the start is moved back against the push direction in
//    `step`s until the descent is clear (at most `max_shift`), else the push is rejected;
//  - sweep: the tip then moves `distance` along the direction; its swept volume (a horizontal
//    capsule at the push height plus the finger above it) is checked cell by cell, giving the
//    objects it touches in order of travel. The first one should be the target; with
//    `reject_other_first` a push that would first touch another object is rejected;
//  - finally the push is clipped to the workspace (clip_to_workspace).

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "clutterest/core/choice.hpp"
#include "clutterest/fcl/push_feasibility_settings.hpp"
#include "clutterest/interaction/feasibility.hpp"
#include "clutterest/interaction/strategy.hpp"
#include "clutterest/uncertainty/map.hpp"

namespace clutterest {

struct PushFeasibility {
  using Settings = PushFeasibilitySettings;  ///< fcl/push_feasibility_settings.hpp (no FCL there)
  using Scene = Settings::Scene;
  using Tip = Settings::Tip;
  static constexpr std::string_view name = Settings::name;  ///< its name in a Choice (core/choice.hpp)
  static constexpr std::string_view label = Settings::label;
  Settings settings;

  static std::vector<Preset<PushFeasibility>> presets() {
    return {
        {Settings::shapes_name, Settings::shapes_label, [](PushFeasibility& p) { p.settings.use_estimated_shapes(); }}};
  }

  /// The full answer: the feasibility result plus what the sweep touches.
  struct Report {
    FeasibilityResult result;
    std::vector<int> sweep_objects;   ///< estimate indices touched by the sweep, by travel order
    bool sweep_hits_unknown = false;  ///< the sweep touches an unlabelled obstacle
    int columns = 0;                  ///< scene columns near the push (FCL boxes)
  };

  FeasibilityResult check(const Push& push, const PushContext& ctx) const { return analyse(push, ctx).result; }

  Report analyse(const Push& push, const PushContext& ctx) const {
    check_push(push);
    const Settings& st = settings;
    CLUTTEREST_CHECK(
        st.tip_radius > 0.0f && st.tip_length >= 0.0f && st.cell > 0.0f && st.step > 0.0f && st.max_shift >= 0.0f,
        "PushFeasibility: tip_radius, cell and step must be positive");
    CLUTTEREST_CHECK(st.approach_height > push.start.z(),
                     "PushFeasibility: approach_height must be above the push height");
    Report rep;
    rep.result.push = push;
    const float z = push.start.z();
    if (z - st.tip_radius <= 0.0f) {
      rep.result.reason = "push height " + std::to_string(z) + " m puts the fingertip into the table";
      return rep;
    }
    const std::vector<Column> cols = columns(push, ctx);
    rep.columns = static_cast<int>(cols.size());
    std::vector<std::unique_ptr<fcl::CollisionObjectd>> boxes;
    boxes.reserve(cols.size());
    for (const Column& c : cols) {
      auto g = std::make_shared<fcl::Boxd>(c.size, c.size, c.height);
      fcl::Transform3d tf = fcl::Transform3d::Identity();
      tf.translation() = Eigen::Vector3d(c.x, c.y, 0.5 * c.height);
      boxes.push_back(std::make_unique<fcl::CollisionObjectd>(g, tf));
    }
    const fcl::CollisionObjectd table = table_object(ctx.uncertainty.grid);

    // Descent.
    const int steps = static_cast<int>(std::floor(st.max_shift / st.step + 1e-4f));
    const Vec3 d = push.direction;
    int found = -1;
    for (int k = 0; k <= steps && found < 0; ++k) {
      const Vec3 s = push.start - (static_cast<float>(k) * st.step) * d;
      const fcl::CollisionObjectd tip = descent_object(s, d);
      if (collides(tip, table)) break;  // cannot happen above the table; kept for safety
      bool hit = false;
      for (std::size_t i = 0; i < boxes.size() && !hit; ++i) {
        if (!near(cols[i], s.head<2>(), st.tip_radius)) continue;
        hit = collides(tip, *boxes[i]);
      }
      if (!hit) found = k;
    }
    if (found < 0) {
      rep.result.reason = "descent blocked within " + std::to_string(st.max_shift) + " m behind the start";
      return rep;
    }
    Push moved = push;
    moved.start = push.start - (static_cast<float>(found) * st.step) * d;
    FeasibilityResult r = clip_to_workspace(moved, ctx.uncertainty.grid, st.workspace_margin, st.min_distance);
    r.shifted = static_cast<float>(found) * st.step;
    if (!r.feasible) {
      rep.result = r;
      return rep;
    }

    // Sweep: which columns the moving tip touches, ordered by travel.
    const fcl::CollisionObjectd sweep = sweep_object(r.push);
    std::vector<std::pair<float, int>> touched;  // (travel, label)
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      if (!collides(sweep, *boxes[i])) continue;
      const Vec2 q = Vec2(cols[i].x, cols[i].y) - r.push.start.head<2>();
      touched.emplace_back(q.dot(d.head<2>()), cols[i].label);
    }
    std::sort(touched.begin(), touched.end());
    for (const auto& [t, label] : touched) {
      if (label < 0) {
        rep.sweep_hits_unknown = true;
        continue;
      }
      if (std::find(rep.sweep_objects.begin(), rep.sweep_objects.end(), label) == rep.sweep_objects.end()) {
        rep.sweep_objects.push_back(label);
      }
    }
    if (st.reject_other_first && push.object >= 0 && !rep.sweep_objects.empty() &&
        rep.sweep_objects.front() != push.object) {
      r.feasible = false;
      r.reason = "the sweep touches object " + std::to_string(rep.sweep_objects.front()) + " before the target " +
                 std::to_string(push.object);
      rep.result = r;
      return rep;
    }
    if (r.shifted > 0.0f) {
      r.reason = "start moved back " + std::to_string(r.shifted) + " m to clear the descent" +
                 (r.reason.empty() ? "" : "; " + r.reason);
    }
    rep.result = r;
    return rep;
  }

 private:
  struct Column {
    double x = 0, y = 0;  ///< centre, metres
    double size = 0;      ///< edge length, metres
    double height = 0;    ///< top above the table, metres
    int label = -1;       ///< estimate index, -1 = unknown / unlabelled
  };

  static bool collides(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
    fcl::CollisionRequestd req;
    fcl::CollisionResultd res;
    fcl::collide(&a, &b, req, res);
    return res.isCollision();
  }

  static bool near(const Column& c, const Vec2& xy, float reach) {
    const double m = reach + 0.75 * c.size;
    return std::abs(c.x - xy.x()) <= m && std::abs(c.y - xy.y()) <= m;
  }

  fcl::Transform3d yaw_frame(const Vec3& centre, const Vec3& dir) const {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.linear() = Eigen::AngleAxisd(std::atan2(dir.y(), dir.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    tf.translation() = centre.cast<double>();
    return tf;
  }

  /// The tip's swept volume while descending to `s` (tip centre at s.z at the bottom).
  fcl::CollisionObjectd descent_object(const Vec3& s, const Vec3& dir) const {
    const double r = settings.tip_radius;
    const double top = settings.approach_height + settings.tip_length;
    const double len = top - s.z();  // from the tip centre up to the finger's top
    const Vec3 centre(s.x(), s.y(), static_cast<float>(s.z() + 0.5 * len));
    if (settings.tip == Tip::capsule) {
      return fcl::CollisionObjectd(std::make_shared<fcl::Capsuled>(r, len), yaw_frame(centre, dir));
    }
    const Vec3 bc(s.x(), s.y(), static_cast<float>(s.z() - r + 0.5 * (len + r)));
    return fcl::CollisionObjectd(std::make_shared<fcl::Boxd>(2 * r, 2 * r, len + r), yaw_frame(bc, dir));
  }

  /// The tip's swept volume along the push: the tip path (horizontal capsule or box) and the
  /// finger above it, one box from the tip centre up tip_length.
  fcl::CollisionObjectd sweep_object(const Push& p) const {
    const double r = settings.tip_radius;
    const Vec3 mid = p.start + 0.5f * p.distance * p.direction;
    if (settings.tip == Tip::capsule) {
      // Capsule axis along the push (FCL capsules run along local z: rotate z onto the direction).
      fcl::Transform3d tf = fcl::Transform3d::Identity();
      const Eigen::Vector3d dz = p.direction.cast<double>().normalized();
      tf.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), dz).toRotationMatrix();
      tf.translation() = mid.cast<double>();
      return fcl::CollisionObjectd(std::make_shared<fcl::Capsuled>(r, p.distance), tf);
    }
    const Vec3 c(mid.x(), mid.y(), static_cast<float>(p.start.z() - r + 0.5 * (settings.tip_length + r)));
    return fcl::CollisionObjectd(std::make_shared<fcl::Boxd>(p.distance + 2 * r, 2 * r, settings.tip_length + r),
                                 yaw_frame(c, p.direction));
  }

  static fcl::CollisionObjectd table_object(const MapGrid& g) {
    const double w = g.width * static_cast<double>(g.resolution) + 1.0;
    const double h = g.height * static_cast<double>(g.resolution) + 1.0;
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() =
        Eigen::Vector3d(g.x_min + 0.5 * g.width * g.resolution, g.y_max - 0.5 * g.height * g.resolution, -0.05);
    return fcl::CollisionObjectd(std::make_shared<fcl::Boxd>(w, h, 0.1), tf);
  }

  /// Columns of the scene near the push: within reach of the segment from the furthest shifted
  /// start to the end.
  std::vector<Column> columns(const Push& push, const PushContext& ctx) const {
    const Settings& st = settings;
    const HeightMap& hm = ctx.heights;
    const MapGrid& g = hm.grid;
    CLUTTEREST_CHECK(hm.height.width == g.width && hm.height.height == g.height,
                     "PushFeasibility: height map images do not match its grid");
    const int k = std::max(1, static_cast<int>(std::lround(st.cell / g.resolution)));
    const double size = k * static_cast<double>(g.resolution);

    // Per-pixel scene height and label.
    const bool shapes = st.scene == Scene::estimated_shapes;
    Image<float> sh;
    Image<int> sl;
    if (shapes) {
      sh = Image<float>(g.width, g.height, 0.0f);
      sl = Image<int>(g.width, g.height, -1);
      for (std::size_t o = 0; o < ctx.estimates.size(); ++o) {
        const Cloud& pts = ctx.estimates[o].shape.points;
        for (Eigen::Index i = 0; i < pts.cols(); ++i) {
          int u = 0, v = 0;
          if (!g.pixel(pts(0, i), pts(1, i), u, v)) continue;
          if (pts(2, i) > sh(u, v)) sh(u, v) = pts(2, i), sl(u, v) = static_cast<int>(o);
        }
      }
    }
    const Vec2 a = (push.start - st.max_shift * push.direction).head<2>();
    const Vec2 b = push.end().head<2>();
    const double reach = st.tip_radius + size;
    const Vec2 lo = a.cwiseMin(b).array() - static_cast<float>(reach);
    const Vec2 hi = a.cwiseMax(b).array() + static_cast<float>(reach);
    std::vector<Column> out;
    for (int cv = 0; cv * k < g.height; ++cv) {
      for (int cu = 0; cu * k < g.width; ++cu) {
        const Vec2 c = (g.centre(cu * k, cv * k) +
                        g.centre(std::min(g.width - 1, cu * k + k - 1), std::min(g.height - 1, cv * k + k - 1))) *
                       0.5f;
        if (c.x() < lo.x() || c.x() > hi.x() || c.y() < lo.y() || c.y() > hi.y()) continue;
        if (segment_distance(c, a, b) > reach) continue;
        float top = 0.0f;
        int label = -1;
        bool unknown = false;
        for (int v = cv * k; v < std::min(g.height, cv * k + k); ++v) {
          for (int u = cu * k; u < std::min(g.width, cu * k + k); ++u) {
            if (shapes) {
              if (sh(u, v) > top) top = sh(u, v), label = sl(u, v);
              continue;
            }
            const float h = hm.height(u, v);
            if (std::isnan(h)) {
              unknown = true;
              continue;
            }
            if (h > top) top = h, label = hm.instance(u, v) > 0 ? hm.instance(u, v) - 1 : -1;
          }
        }
        if (!shapes && unknown && st.unknown_is_obstacle && top < st.unknown_height) {
          top = st.unknown_height, label = -1;
        }
        if (top < st.min_height) continue;
        Column col;
        col.x = c.x(), col.y = c.y(), col.size = size, col.height = top, col.label = label;
        out.push_back(col);
      }
    }
    return out;
  }

  static double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
    const Vec2 ab = b - a;
    const float l2 = ab.squaredNorm();
    const float t = l2 > 0.0f ? std::clamp((p - a).dot(ab) / l2, 0.0f, 1.0f) : 0.0f;
    return (p - (a + t * ab)).norm();
  }
};

static_assert(PushChecker<PushFeasibility>);

}  // namespace clutterest
