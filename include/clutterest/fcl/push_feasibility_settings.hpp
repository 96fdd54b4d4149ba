#pragma once
// The settings, name and presets of the FCL push check (fcl/push_feasibility.hpp) without FCL's
// headers: for code that configures the check in one unit and runs it in another (the programs
// compile it once, clutterest_app/policies.hpp). Nothing here needs FCL or links it.

#include <string_view>

namespace clutterest {

struct PushFeasibilitySettings {
  static constexpr std::string_view name = "fcl";  ///< the check's name in a Choice (core/choice.hpp)
  static constexpr std::string_view label = "FCL against the height map";
  /// Its one preset: the estimated shapes instead of the height map (use_estimated_shapes).
  static constexpr std::string_view shapes_name = "fcl-shapes";
  static constexpr std::string_view shapes_label = "FCL against the estimated shapes";

  enum class Scene {
    height_map,        ///< the observed height map (what the camera saw)
    estimated_shapes,  ///< the completed shapes of the estimates (includes hidden parts)
  };
  enum class Tip { capsule, box };

  Scene scene = Scene::height_map;
  Tip tip = Tip::capsule;
  float tip_radius = 0.01f;         ///< capsule radius / half-width of the box tip, metres
  float tip_length = 0.06f;         ///< finger length above the tip centre, metres
  float approach_height = 0.30f;    ///< the descent starts with the tip centre here, metres
  float cell = 0.004f;              ///< column size, metres (a multiple of the map resolution)
  float min_height = 0.003f;        ///< columns lower than this are table
  bool unknown_is_obstacle = true;  ///< unobserved cells (height-map scene) are obstacles ...
  float unknown_height = 0.30f;     ///< ... of this height
  float step = 0.004f;              ///< shift step, metres
  float max_shift = 0.10f;          ///< give up beyond this, metres
  bool reject_other_first = false;  ///< reject a sweep that touches a non-target object first
  float workspace_margin = 0.0f;
  float min_distance = 0.03f;

  /// The "fcl-shapes" preset.
  void use_estimated_shapes() { scene = Scene::estimated_shapes; }
};

}  // namespace clutterest
