#pragma once
// The report's data files: results.json, uncertainty.json, scenes.csv, objects.csv, tradeoff.csv.

#include <string>
#include <vector>

#include "clutterest_experiment/aggregate.hpp"

namespace clutterest_experiment {

/// results.json: one object per row; non-baseline rows carry the paired CD differences against
/// baseline and random on the same scenes (m, with the 95 % interval).
json rows_json(const SweepData& d, const std::vector<Row>& rows, int total);

/// uncertainty.json: the diagnostics per difficulty (and pooled).
json uncertainty_json(const SweepData& d);

/// One row per scene, method and threshold.
std::string scenes_csv(const SweepData& d, const std::vector<std::string>& methods, int total);

/// One row per evaluated object and step up to the stop step: state, visible fraction, CD, and
/// its estimate's mean uncertainty (nan when it had none).
std::string objects_csv(const SweepData& d, const std::vector<std::string>& methods, int total);

/// The trade-off curve (tradeoff()), one row per point.
std::string tradeoff_csv(const std::vector<CurvePoint>& pts);

}  // namespace clutterest_experiment
