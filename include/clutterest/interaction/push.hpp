#pragma once
// A push: the pusher descends at `start`, moves `distance` along `direction` parallel to the table,
// then lifts (the paper's Sec. III-D).

#include <string>

#include "clutterest/core/types.hpp"

namespace clutterest {

struct Push {
  Vec3 start = Vec3::Zero();       ///< world frame, metres; z = push height above the table
  Vec3 direction = Vec3::UnitX();  ///< unit vector, z = 0
  float distance = 0.15f;          ///< metres
  int object = -1;                 ///< index of the target object in the estimates, -1 if none

  Vec3 end() const { return start + distance * direction; }
};

/// Throws clutterest::Error unless the push is finite, horizontal, unit-direction, positive-length.
inline void check_push(const Push& p) {
  CLUTTEREST_CHECK(p.start.allFinite() && p.direction.allFinite() && std::isfinite(p.distance),
                   "push has NaN or infinite values");
  CLUTTEREST_CHECK(p.distance > 0.0f, "push distance must be positive, got " + std::to_string(p.distance));
  CLUTTEREST_CHECK(std::abs(p.direction.norm() - 1.0f) < 1e-3f, "push direction must be a unit vector");
  CLUTTEREST_CHECK(std::abs(p.direction.z()) < 1e-3f, "push direction must be parallel to the table");
}

}  // namespace clutterest
