#pragma once
// The World concept: what the InteractiveExplorer needs from a simulator or a real robot.
// observe() -> a top-down RGB-D frame with instance masks; execute(push) -> what happened.

#include <concepts>
#include <functional>
#include <string>
#include <type_traits>

#include "clutterest/core/image.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/interaction/push.hpp"
#include "clutterest/objects/object_model.hpp"
#include "clutterest/sensing/camera.hpp"
#include "clutterest/sensing/observation.hpp"

namespace clutterest {

enum class PushStatus {
  executed,     ///< the arm performed the push
  unreachable,  ///< inverse kinematics found no solution for a waypoint
  collision,    ///< the descent or the sweep would hit something it must not (table, arm)
  failed,       ///< the motion was attempted but did not complete (e.g. tracking error)
  rejected,     ///< refused before execution (feasibility check, out of workspace)
};

inline const char* to_string(PushStatus s) {
  switch (s) {
    case PushStatus::executed:
      return "executed";
    case PushStatus::unreachable:
      return "unreachable";
    case PushStatus::collision:
      return "collision";
    case PushStatus::failed:
      return "failed";
    case PushStatus::rejected:
      return "rejected";
  }
  return "unknown";
}

struct PushOutcome {
  PushStatus status = PushStatus::executed;
  std::string message;        ///< human-readable detail, empty when executed cleanly
  int objects_off_table = 0;  ///< objects that left the workspace during this push
};

template <class W>
concept World = requires(W world, const Push& push) {
  { world.observe() } -> std::convertible_to<Observation>;
  { world.execute(push) } -> std::convertible_to<PushOutcome>;
};

/// A world that also knows the truth, for scoring a run (simulators, e.g. BulletWorld):
/// its objects, their models (meshes in the object frame), poses and whether they left the table.
template <class W>
concept GroundTruthWorld = World<W> && requires(const W w, int i) {
  { w.num_objects() } -> std::convertible_to<int>;
  { w.model(i) } -> std::convertible_to<const ObjectModel&>;
  { w.pose(i) } -> std::convertible_to<Pose>;
  { w.off_table(i) } -> std::convertible_to<bool>;
};

/// Any World behind one type: code around the explorer's loop (InteractiveExplorer::run) is then
/// compiled once for every world a program may drive (the simulator, its processed or segmented
/// frames). It refers to `world`, which must outlive it; a std::function call per observe() and
/// execute() is all it costs.
class AnyWorld {
 public:
  template <World W>
    requires(!std::same_as<std::remove_cvref_t<W>, AnyWorld>)
  explicit AnyWorld(W& world)
      : observe_([&world]() -> Observation { return world.observe(); }),
        execute_([&world](const Push& push) -> PushOutcome { return world.execute(push); }) {}
  Observation observe() { return observe_(); }
  PushOutcome execute(const Push& push) { return execute_(push); }

 private:
  std::function<Observation()> observe_;
  std::function<PushOutcome(const Push&)> execute_;
};
static_assert(World<AnyWorld>);

}  // namespace clutterest
