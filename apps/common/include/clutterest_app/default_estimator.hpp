#pragma once
// The estimator every program runs unless told otherwise (--estimator; the names are those of
// estimators.hpp). Since 2026-12-24 the union with its U_shape measured (docs/uncertainty.md,
// "A measured U_shape"); earlier that day `union` (the same points, the paper's ones floored at
// U 0.5), before it `learned`.

namespace clutterest_app {

inline constexpr const char* default_estimator = "union-calibrated";

}  // namespace clutterest_app
