#pragma once
// Evaluation metrics (the paper's Sec. IV): Chamfer distance per object, aggregated per method and per
// category; better rate; relative error of scale factors.

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/geometry/chamfer.hpp"

namespace clutterest {

/// Mean of |estimate_k - truth_k| / truth_k over the three axes.
inline double scale_relative_error(const Vec3& estimate, const Vec3& truth) {
  CLUTTEREST_CHECK(estimate.allFinite() && truth.allFinite() && (truth.array() > 0.0f).all(),
                   "scale_relative_error: factors must be finite and the truth positive");
  return ((estimate - truth).cwiseAbs().array() / truth.array()).cast<double>().mean();
}

/// Share of objects whose CD dropped (after < before), the paper's Sec. IV "better rate".
inline double better_rate(const std::vector<double>& before, const std::vector<double>& after) {
  CLUTTEREST_CHECK(before.size() == after.size() && !before.empty(),
                   "better_rate: need the same, non-zero number of objects before and after");
  std::size_t better = 0;
  for (std::size_t i = 0; i < before.size(); ++i) better += after[i] < before[i];
  return static_cast<double>(better) / static_cast<double>(before.size());
}

/// Running means of Chamfer distances, overall and per category.
struct ChamferStats {
  struct Sum {
    double cd = 0.0, cd_sq = 0.0;
    std::size_t n = 0;
    double mean() const { return n ? cd / static_cast<double>(n) : 0.0; }
    double mean_sq() const { return n ? cd_sq / static_cast<double>(n) : 0.0; }
  };
  Sum all;
  std::map<std::string, Sum> per_category;

  void add(const std::string& category, const ChamferResult& r) {
    for (Sum* s : {&all, &per_category[category]}) {
      s->cd += r.mean;
      s->cd_sq += r.mean_squared;
      ++s->n;
    }
  }
};

}  // namespace clutterest
