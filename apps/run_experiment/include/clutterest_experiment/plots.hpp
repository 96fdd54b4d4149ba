#pragma once
// The report's figures (Fig. 7: CD and better rate by difficulty; Fig. 9: per challenging scene;
// CD against motions): data files under <out>/plots, drawn by the gnuplot scripts in
// apps/run_experiment/plots, which take their files and labels as gnuplot variables (-e).

#include <string>
#include <vector>

#include "clutterest_experiment/aggregate.hpp"

namespace clutterest_experiment {

/// The folder of the gnuplot scripts (style.gp, fig7.gp, fig9.gp, tradeoff.gp): the install
/// prefix's share/clutterest/plots, else the source tree's apps/run_experiment/plots
/// (clutterest_app/default_model.hpp). Throws clutterest::Error naming the places looked at, or
/// the first script that is missing.
std::string plot_scripts_dir();

/// Writes the data files and gnuplot.sh (the commands, to redraw by hand) under <out>/plots and
/// runs it (pngcairo). Returns the PNG paths written; a failing gnuplot is reported in
/// `warnings`, not fatal.
std::vector<std::string> write_plots(const std::string& out, const SweepData& d, const std::vector<Row>& rows,
                                     const std::vector<std::string>& methods, const std::vector<CurvePoint>& curve,
                                     int total, std::vector<std::string>& warnings);

}  // namespace clutterest_experiment
