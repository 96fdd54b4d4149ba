#pragma once
// ProcessedWorld: a World whose observations go through DepthProcessing (sensing/
// depth_processing.hpp: completion and smoothing inside the frame's own masks) before the
// explorer sees them; pushes and the ground truth (for scoring) pass through unchanged.

#include "clutterest/explore/world.hpp"
#include "clutterest/sensing/depth_processing.hpp"

namespace clutterest_app {

template <clutterest::World W>
struct ProcessedWorld {
  W& world;
  clutterest::DepthProcessing processing;

  clutterest::Observation observe() {
    clutterest::Observation obs = world.observe();
    processing.apply(obs);
    return obs;
  }
  clutterest::PushOutcome execute(const clutterest::Push& push) { return world.execute(push); }

  int num_objects() const requires clutterest::GroundTruthWorld<W> { return world.num_objects(); }
  const clutterest::ObjectModel& model(int i) const requires clutterest::GroundTruthWorld<W> { return world.model(i); }
  clutterest::Pose pose(int i) const requires clutterest::GroundTruthWorld<W> { return world.pose(i); }
  bool off_table(int i) const requires clutterest::GroundTruthWorld<W> { return world.off_table(i); }
};

}  // namespace clutterest_app
