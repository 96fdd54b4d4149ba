#pragma once
// The report of a sweep (sweep.hpp), written by the merge step: results.json (one row per
// difficulty, method and threshold), uncertainty.json, CSV per scene and method, per object, the
// accuracy-efficiency trade-off (results.hpp), a markdown table in the layout of the paper's
// Tables I and II (tables.hpp), and gnuplot figures (plots.hpp). The statistics: aggregate.hpp.

#include <string>
#include <vector>

#include "clutterest_experiment/aggregate.hpp"
#include "clutterest_experiment/sweep_data.hpp"

namespace clutterest_experiment {

/// Everything the merge step writes into `out`.
struct Report {
  std::vector<Row> rows;
  std::vector<std::string> pngs, warnings;
  std::string markdown;
};

/// Writes the report of `d` into `out` for the methods of `wanted` present in the data (with
/// `plots`, the figures too: throws clutterest::Error first when their scripts are missing).
Report write_report(const std::string& out, const SweepData& d, const std::vector<std::string>& wanted,
                    bool plots = true);

}  // namespace clutterest_experiment
