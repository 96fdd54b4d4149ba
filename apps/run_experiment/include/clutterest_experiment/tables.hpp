#pragma once
// tables.md: the markdown tables in the layout of the paper's Tables I and II, the relative and
// paired reductions, the uncertainty diagnostics, the pushes' outcomes and the episodes' cost.

#include <string>
#include <vector>

#include "clutterest_experiment/aggregate.hpp"

namespace clutterest_experiment {

/// `x` with `prec` decimals, "-" when not finite.
std::string fmt(double x, int prec);
/// `x` as a percentage with `prec` decimals, "-" when not finite.
std::string pct(double x, int prec = 1);
/// A threshold as the tables print it.
std::string thr(float t);
/// One cell "mean [lo, hi]" (mm) of paired_cd, or "-" when a method did not run.
std::string paired_cell(const SweepData& d, const std::vector<std::string>& methods, const std::string& column,
                        const char* a, const char* b, float threshold, int total);
/// The row of (difficulty, method, threshold), nullptr when none.
const Row* find_row(const std::vector<Row>& rows, const std::string& diff, const std::string& m, float t);
/// Relative CD reduction of `a` against `b`: (b - a) / b.
double reduction(double a, double b);

/// The whole of tables.md.
std::string tables_markdown(const SweepData& d, const std::vector<Row>& rows, const std::vector<std::string>& methods,
                            int total, const std::vector<CurvePoint>& curve);

}  // namespace clutterest_experiment
