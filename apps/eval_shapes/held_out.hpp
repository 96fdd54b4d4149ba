#pragma once
// eval_shapes' held-out results: one record per view and the tables and JSON written from them
// (held_out.cpp).

#include <cstdint>
#include <string>
#include <vector>

#include "clutterest/geometry/chamfer.hpp"

namespace eval_shapes {

inline constexpr const char* kMethods[] = {"ours",   "visible", "extruded",   "prism_implicit",
                                           "oracle", "paper",   "paper_seen", "union"};
inline constexpr int kNumMethods = 8;

struct ViewResult {
  std::string category;
  float visible_fraction = 1.0f;
  bool ours_fallback = false, paper_fallback = false;  ///< the estimator returned its prism fallback
  bool paper_seen_fallback = false, union_fallback = false;
  double ours_iterations = 0.0, paper_iterations = 0.0;  ///< proposal-iterations of the refinement
  long long paper_accepted = 0;  ///< refined points of the paper's configuration that passed 1 - g < 0.2
  clutterest::ChamferResult cd[kNumMethods];
  double scale_error_ours = 0.0, scale_error_prism = 0.0;
};

/// The run's settings, as written with the results.
struct HeldOutRun {
  int views = 0;
  std::uint64_t seed = 0;
  std::string profile, objects_dir, model_path, optimizer;
  float converged_step = 0.0f;
  double seconds = 0.0;
  std::string json_path, markdown_path;  ///< "" = not written
};

/// Prints the table; writes the JSON (per method, per category, per view) and the markdown section.
void report_held_out(const std::vector<ViewResult>& results, const HeldOutRun& run);

}  // namespace eval_shapes
