#pragma once
// plan_push's inputs and its scoring: the options, the observation read from files (depth PNG,
// mask PNG, camera JSON), the per-object summary and the --truth file with its score
// (eval/scoring.hpp, docs/reproduction.md).

#include <cstdint>
#include <string>
#include <vector>

#include "clutterest/explore/exploration_step.hpp"
#include "clutterest/eval/scoring.hpp"
#include "clutterest_app/default_estimator.hpp"
#include "clutterest_app/json.hpp"

namespace plan_push {

using clutterest::Pose;
using clutterest::ScoringSettings;
using clutterest::TriangleMesh;
using clutterest_app::json;

struct Options {
  std::string depth, mask, camera, out = "plan_out", truth;
  std::string estimator = clutterest_app::default_estimator;  // or union | learned | paper | prism | passthrough
  std::string model;                                          // "" = the lookup of clutterest_app/default_model.hpp
  std::string strategy = "guided";                            // guided | guided-fig4 | random | exposure
  std::string checker = "fcl";                                // fcl | fcl-shapes | heightmap | workspace
  std::string arm = "ur5";            // ur5 (the simulated mount's reach, when built with Bullet) | none
  std::string masks = "given";        // given (--mask) | auto (PCL from the depth image alone)
  int depth_filter = 0;               // px radius of the depth smoothing inside each mask, 0 = off
  bool depth_completion = false;      // fill lost pixels inside each mask first (sensing/depth_completion.hpp)
  std::string fusion = "radial-exp";  // radial-exp (Eq. 7) | linear | max
  double depth_scale = 0.001;         // metres per depth unit
  std::uint64_t seed = 0;
  int threads = 0;
  int pushes_done = 0;
  int truth_points = static_cast<int>(ScoringSettings{}.points);
  float threshold = 0.15f;
  float distance = 0.15f;
  float push_height = 0.02f;
};

// The true objects of a --truth file: instance id, surface in its own frame, pose.
struct Truth {
  std::vector<int> instances;
  std::vector<TriangleMesh> meshes;
  std::vector<Pose> poses;
};

/// The frame of --depth, --mask and --camera (no --mask: an empty mask); throws naming the file
/// and what is wrong.
clutterest::Observation read_observation(const Options& o);
/// Per estimate: instance, points, frame, scale, uncertainty, cloud file name.
json object_summary(const clutterest::ExplorationStep& rec);
Truth read_truth(const std::string& path);
/// The --mask id of estimate instance `id`: itself when `given_of` is empty (the estimates carry
/// the mask's ids), else given_of[id] (--masks auto: segment -> matched mask id, 0 = none).
int given_id(const std::vector<int>& given_of, int id);
/// The library's scoring rule of one view: every true object, estimated or missing.
json score_against(const Truth& t, const clutterest::ExplorationStep& rec, const Options& o,
                   const std::vector<int>& given_of);

}  // namespace plan_push
