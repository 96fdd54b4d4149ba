#pragma once
// eval_shapes --occluded: shape completion and its uncertainty by occlusion, on bin scenes of the
// Bullet adapter (the dense protocol, docs/reproduction.md). Every object on the table at the
// first view is one sample; its visible fraction (eval/occlusion.hpp) puts it in a bin
// (>= 0.9, 0.5-0.9, < 0.5), and each method's CD is averaged per bin. The methods run through the
// explorer's perception step (estimation, the free-space rule, the hidden extent, fusion, the map):
//   ours, paper, prism_implicit   as in the view evaluation, with the hidden extent;
//   ours_no_hidden                ours without the hidden extent under occluders;
//   extruded, visible, oracle     the extruded prism of the mask, the observed points, a second
//                                 sampling of the truth.
// The uncertainty diagnostics use ours' per-object mean uncertainty (the map's, Eq. (8)):
// Spearman's rho against ours' CD, AUROC for "visible < 0.5", median of objects >= 0.9 visible.

#include <string>
#include <vector>

namespace eval_shapes {

struct OccludedOptions {
  int scenes = 10;
  std::uint64_t seed = 7000001;  ///< scene k is derive_seed(seed, k); sweeps use other seeds
  std::string difficulty = "hard";
  std::string model_path, objects_dir, json_path, markdown_path;
  int threads = 2;
  int truth_points = 4096;
  std::string pixel_rule = "mean";  ///< the map's PixelRule: max or mean
  int seen_tolerance = 0;           ///< the map's MapBuilder::Settings::seen_tolerance
  std::string fusion =
      "radial-exp";  ///< Eq. (7), one of its presets (another lambda), or another policy (clutterest_app::Fusion)
  std::string sensor = "exact";       ///< exact | realistic (docs/sensor.md)
  int depth_filter = -1;              ///< px smoothing inside the masks; -1: 4 with a noisy sensor, 0 = off
  bool depth_completion = false;      ///< fill the pixels the sensor lost inside each mask first
  bool freeze_at_rest = true;         ///< the simulator freezes objects at rest (PhysicsSettings::freeze_at_rest)
  bool support = true;                ///< completions rest on their support (sensing/support.hpp)
  std::string estimator = "learned";  ///< what the "ours" column runs (clutterest_app/estimators.hpp)
  /// When set: every completed point of ours as a CSV row (calibration of U_shape).
  std::string point_errors_path;
};

/// The names --fusion accepts: the programs' fusion flags (clutterest_app::fusion_flags()).
std::vector<std::string> occluded_fusion_names();

/// Runs the evaluation and prints (and optionally writes) the tables; returns the exit code.
int run_occluded(const OccludedOptions& o);

}  // namespace eval_shapes
