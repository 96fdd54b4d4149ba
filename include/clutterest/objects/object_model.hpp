#pragma once
// One object of the catalogue (or of an external mesh directory): its watertight mesh in its own
// frame (origin at the centre of its bounding box, z up, resting on its largest stable face when
// dropped), its mass, and convex parts for physics.

#include <string>
#include <vector>

#include "clutterest/geometry/mesh.hpp"

namespace clutterest {

struct ObjectModel {
  std::string name;                        ///< e.g. "cracker_box"
  std::string category;                    ///< box, cylinder, bottle, fruit, banana, bowl, mug, external
  TriangleMesh mesh;                       ///< watertight, metres, object frame
  float mass = 0.1f;                       ///< kg
  bool concave = false;                    ///< true when the mesh is not its own convex hull (bowl, mug)
  std::vector<TriangleMesh> convex_parts;  ///< convex decomposition for physics (one part = the hull)
};

}  // namespace clutterest
