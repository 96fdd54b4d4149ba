#pragma once
// Shared by the Bullet tests.

#include "clutterest/core/types.hpp"
#include "clutterest/objects/object_model.hpp"
#include "clutterest/objects/primitives.hpp"

namespace clutterest_test {

/// A solid box of edge lengths `size` (one convex part).
inline clutterest::ObjectModel box_model(const clutterest::Vec3& size, float mass) {
  clutterest::ObjectModel o;
  o.name = "box";
  o.category = "box";
  o.mesh = clutterest::make_box(size);
  o.mass = mass;
  o.convex_parts = {o.mesh};
  return o;
}

}  // namespace clutterest_test
