#pragma once
// ScriptedWorld: an analytic World for testing the exploration loop end to end without a
// physics engine. Objects are upright prisms (boxes with a yaw, vertical cylinders) standing on
// the table; observe() ray-casts them exactly with the camera; execute() moves the pusher tip (a
// vertical disc of `pusher_radius` at the push height) along the push and translates the first
// object it touches by the remaining distance (no rotation, no chains, no friction).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/explore/world.hpp"

namespace clutterest {

struct ScriptedObject {
  enum class Kind { box, cylinder };
  Kind kind = Kind::box;
  Vec2 centre = Vec2::Zero();             ///< world x-y of the footprint centre, metres
  float yaw = 0.0f;                       ///< box yaw about z, radians
  Vec3 size = Vec3(0.05f, 0.05f, 0.05f);  ///< box: full x, y, z extents; cylinder: diameter, -, height

  static ScriptedObject box(Vec2 c, Vec3 size, float yaw = 0.0f) {
    ScriptedObject o;
    o.kind = Kind::box, o.centre = c, o.size = size, o.yaw = yaw;
    return o;
  }
  static ScriptedObject cylinder(Vec2 c, float diameter, float height) {
    ScriptedObject o;
    o.kind = Kind::cylinder, o.centre = c, o.size = Vec3(diameter, diameter, height);
    return o;
  }

  float height() const { return size.z(); }
  /// x-y point in the object's footprint frame.
  Vec2 local(const Vec2& p) const {
    const Vec2 q = p - centre;
    const float c = std::cos(yaw), s = std::sin(yaw);
    return Vec2(c * q.x() + s * q.y(), -s * q.x() + c * q.y());
  }
  /// x-y distance from p to the footprint (0 inside).
  float footprint_distance(const Vec2& p) const {
    const Vec2 q = local(p);
    if (kind == Kind::cylinder) return std::max(0.0f, q.norm() - 0.5f * size.x());
    const Vec2 e(std::abs(q.x()) - 0.5f * size.x(), std::abs(q.y()) - 0.5f * size.y());
    return Vec2(std::max(e.x(), 0.0f), std::max(e.y(), 0.0f)).norm();
  }
  /// Entry distance t > 0 of the ray o + t * r (world), or +inf when it misses.
  float ray_entry(const Vec3& o, const Vec3& r) const {
    float t0 = 0.0f, t1 = std::numeric_limits<float>::infinity();
    auto slab = [&](float org, float dir, float lo, float hi) {
      if (std::abs(dir) < 1e-12f) return org >= lo && org <= hi;
      float a = (lo - org) / dir, b = (hi - org) / dir;
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a), t1 = std::min(t1, b);
      return t0 <= t1;
    };
    if (!slab(o.z(), r.z(), 0.0f, size.z())) return std::numeric_limits<float>::infinity();
    const Vec2 lo = local(o.head<2>());
    const float c = std::cos(yaw), s = std::sin(yaw);
    const Vec2 lr(c * r.x() + s * r.y(), -s * r.x() + c * r.y());
    if (kind == Kind::box) {
      if (!slab(lo.x(), lr.x(), -0.5f * size.x(), 0.5f * size.x()) ||
          !slab(lo.y(), lr.y(), -0.5f * size.y(), 0.5f * size.y())) {
        return std::numeric_limits<float>::infinity();
      }
    } else {
      const float rad = 0.5f * size.x();
      const float a = lr.squaredNorm(), b = 2.0f * lo.dot(lr), cc = lo.squaredNorm() - rad * rad;
      if (a < 1e-12f) {
        if (cc > 0.0f) return std::numeric_limits<float>::infinity();
      } else {
        const float disc = b * b - 4.0f * a * cc;
        if (disc < 0.0f) return std::numeric_limits<float>::infinity();
        const float sq = std::sqrt(disc);
        t0 = std::max(t0, (-b - sq) / (2.0f * a));
        t1 = std::min(t1, (-b + sq) / (2.0f * a));
        if (t0 > t1) return std::numeric_limits<float>::infinity();
      }
    }
    return t0 > 0.0f ? t0 : std::numeric_limits<float>::infinity();
  }
};

struct ScriptedWorld {
  struct Settings {
    Camera camera = Camera::top_down();
    float pusher_radius = 0.01f;  ///< tip radius, metres
    float workspace_half = 0.5f;  ///< objects whose centre leaves |x|, |y| <= this fall off
    bool shuffle_ids = false;     ///< permute mask ids in every observation (ids not stable)
    std::uint64_t seed = 0;       ///< for shuffle_ids
  };
  Settings settings;
  std::vector<ScriptedObject> objects;
  std::vector<Push> pushes;  ///< every push received, in order
  int observations = 0;

  ScriptedWorld() = default;
  explicit ScriptedWorld(std::vector<ScriptedObject> objs) : objects(std::move(objs)) {}

  Observation observe() {
    const Camera& cam = settings.camera;
    cam.validate();
    const int w = cam.intrinsics.width, h = cam.intrinsics.height;
    std::vector<std::uint16_t> ids(objects.size());
    std::iota(ids.begin(), ids.end(), std::uint16_t{1});
    if (settings.shuffle_ids) {
      Rng rng(derive_seed(settings.seed, static_cast<std::uint64_t>(observations)));
      for (std::size_t i = ids.size(); i > 1; --i) std::swap(ids[i - 1], ids[rng.below(i)]);
    }
    ++observations;
    Observation obs;
    obs.camera = cam;
    obs.depth = DepthImage(w, h, 0.0f);
    obs.mask = InstanceMask(w, h, 0);
    const Vec3 origin = cam.camera_to_world.translation();
    const Mat3 rot = cam.camera_to_world.linear();
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        // Ray with camera-frame z = 1: the hit's t is its depth along the optical axis.
        const Vec3 r = rot * cam.unproject(static_cast<float>(u), static_cast<float>(v), 1.0f);
        float best = std::numeric_limits<float>::infinity();
        std::uint16_t id = 0;
        for (std::size_t k = 0; k < objects.size(); ++k) {
          const float t = objects[k].ray_entry(origin, r);
          if (t < best) best = t, id = ids[k];
        }
        if (id == 0 && r.z() < 0.0f) best = -origin.z() / r.z();  // the table plane
        if (std::isfinite(best)) {
          obs.depth(u, v) = best;
          obs.mask(u, v) = id;
        }
      }
    }
    return obs;
  }

  PushOutcome execute(const Push& push) {
    check_push(push);
    pushes.push_back(push);
    PushOutcome out;
    const float rp = settings.pusher_radius;
    const float bottom = push.start.z() - rp;
    auto touches = [&](const ScriptedObject& o, const Vec2& p) {
      return o.height() > bottom && o.footprint_distance(p) < rp;
    };
    for (std::size_t k = 0; k < objects.size(); ++k) {
      if (touches(objects[k], push.start.head<2>())) {
        out.status = PushStatus::collision;
        out.message = "descent hits object " + std::to_string(k);
        return out;
      }
    }
    // March the tip in 1 mm steps; the first object touched rides along for the rest.
    const int steps = std::max(1, static_cast<int>(std::ceil(push.distance / 0.001f)));
    for (int i = 1; i <= steps; ++i) {
      const float s = push.distance * static_cast<float>(i) / static_cast<float>(steps);
      const Vec2 p = (push.start + s * push.direction).head<2>();
      for (std::size_t k = 0; k < objects.size(); ++k) {
        if (!touches(objects[k], p)) continue;
        objects[k].centre += (push.distance - s) * push.direction.head<2>();
        const Vec2 c = objects[k].centre;
        if (std::abs(c.x()) > settings.workspace_half || std::abs(c.y()) > settings.workspace_half) {
          objects.erase(objects.begin() + static_cast<std::ptrdiff_t>(k));
          out.objects_off_table = 1;
        }
        return out;
      }
    }
    out.message = "the push touched nothing";
    return out;
  }
};

}  // namespace clutterest
