#pragma once
// One top-down RGB-D frame with instance masks: what a World's observe() returns and what the
// maps and the explorer read.

#include "clutterest/core/image.hpp"
#include "clutterest/sensing/camera.hpp"

namespace clutterest {

struct Observation {
  DepthImage depth;   ///< metres along the optical axis, 0 = no return
  InstanceMask mask;  ///< 0 = background, 1..N = objects (ids need not be stable across frames)
  ColorImage color;   ///< may be empty
  Camera camera;
};

}  // namespace clutterest
