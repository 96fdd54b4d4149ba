#pragma once
// The estimator every program runs unless told otherwise (--estimator; the names are those of
// estimators.hpp). Since 2026-12-24 the union with its U_shape measured (docs/uncertainty.md,
// "A measured U_shape"); earlier that day `union` (the same points, the paper's ones floored at
// U 0.5), before it `learned`. With the realistic sensor the same points with the table measured
// with that sensor (default_estimator_for; docs/uncertainty.md, registered run of 2026-12-24).

#include <string_view>

namespace clutterest_app {

inline constexpr const char* default_estimator = "union-calibrated";

/// The default for a program's --sensor (exact | realistic) when no --estimator is given.
inline const char* default_estimator_for(std::string_view sensor) {
  return sensor == "realistic" ? "union-calibrated-realistic" : default_estimator;
}

}  // namespace clutterest_app
