#pragma once
// eval_shapes --calibration: what the learned fields say against the truth, on the same held-out
// views as the completion table (train/views.hpp, seed --seed). Per view:
//   - the shape field's confidence on samples of the true surface and at 1, 2, 5 and 10 mm off it
//     along the outward normal (points whose true distance is below 0.8 x the offset, in concave
//     places, are left out);
//   - reliability of the shape field on the training queries of the view (the trainer's query
//     mix and labels, a 1 - g shell of ExampleSettings' width): the target's expected calibration
//     error;
//   - reliability of refined proposals: Gaussian proposals refined as the paper does (Adam lr 0.1,
//     20 iterations) on the field built from the paper's scale estimate, each labelled by whether
//     it lies within the label shell of the true surface in the field's frame;
//   - reliability of the scale field on the trainer's scale queries (IoU >= 0.75, Eq. 2);
//   - how many refined proposals pass 1 - g < 0.2, in both readings of the paper's refinement
//     (every iterate, the final one), and their CD.
// Writes the JSON, a reliability diagram (PNG through gnuplot) and a markdown section.

#include <cstdint>
#include <string>

namespace eval_shapes {

struct CalibrationOptions {
  int views = 240;
  std::uint64_t seed = 2000003;
  std::string profile = "paper";
  std::string model_path, objects_dir, json_path, markdown_path, png_path;
  int threads = 2;
  int truth_points = 4096;
  int bins = 10;
  int surface_samples = 512;     ///< per view and offset
  int refined_proposals = 4096;  ///< per view, for the refined-proposal reliability
};

/// Runs the measurement, prints the summary, writes what was asked; returns the exit code.
int run_calibration(const CalibrationOptions& o);

}  // namespace eval_shapes
