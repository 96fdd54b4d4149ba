// The dose-response (dose.hpp).
#include "clutterest_experiment/dose.hpp"

#include <cmath>
#include <sstream>

#include "clutterest/core/error.hpp"
#include "clutterest_experiment/aggregate.hpp"
#include "clutterest_experiment/tables.hpp"

namespace clutterest_experiment {

DoseResponse dose_response(const SweepData& d, const std::string& a, const std::string& b, int k,
                           const std::vector<std::string>& levels, std::uint64_t seed, int resamples) {
  CLUTTEREST_CHECK(!d.thresholds.empty(), "dose_response: the sweep has no threshold");
  CLUTTEREST_CHECK(k >= 0, "dose_response: k must be >= 0");
  CLUTTEREST_CHECK(!levels.empty(), "dose_response: needs at least one occlusion level");
  const float t0 = d.thresholds.front();
  DoseResponse r;
  r.a = a, r.b = b, r.k = k;
  for (const auto& diff : levels) {
    DoseResponse::Level lv;
    lv.difficulty = diff;
    std::vector<clutterest::SceneSum> sa, sb;
    double occ = 0.0;
    if (d.episodes.count(diff)) {
      for (const auto& [scene, eps] : d.episodes.at(diff)) {
        const std::optional<PairedScene> p = paired_scene(eps, a, b, t0, k);
        if (!p) continue;
        const clutterest::SceneSum ca = p->sa, cb = p->sb;
        if (!(ca.count > 0.0 && cb.count > 0.0)) continue;
        double vis = 0.0;
        std::size_t nv = 0;
        for (double v : start_visibility(*p->ra, p->oa))
          if (std::isfinite(v)) vis += v, ++nv;
        if (nv == 0) continue;  // no visibility recorded: the scene has no x
        const double o = 1.0 - vis / static_cast<double>(nv);
        sa.push_back(ca), sb.push_back(cb);
        occ += o;
        r.occlusion.push_back(o);
        r.diff_mm.push_back(1e3 * (ca.sum / ca.count - cb.sum / cb.count));
        r.level_of.push_back(static_cast<int>(r.levels.size()));
      }
    }
    lv.scenes = sa.size();
    lv.occlusion = sa.empty() ? std::nan("") : occ / static_cast<double>(sa.size());
    lv.diff = clutterest::bootstrap_paired_difference(sa, sb, seed, resamples);
    lv.cd_b = clutterest::detail::pooled(sb, nullptr);
    r.levels.push_back(lv);
  }
  if (r.occlusion.size() >= 2) {
    r.fit = clutterest::least_squares_line(r.occlusion, r.diff_mm);
    r.slope = clutterest::bootstrap_slope(r.occlusion, r.diff_mm, r.level_of, seed, resamples);
  }
  return r;
}

std::string dose_markdown(const DoseResponse& r) {
  std::ostringstream o;
  o << "### Dose-response: " << r.a << " - " << r.b << " at k = " << r.k << " against occlusion\n\n"
    << "Occlusion of a scene: 1 - the mean visible fraction of its evaluated objects at step 0. A - B: the "
       "difference of the scenes' mean CD (mm), paired. Slope: least squares over every scene, 95 % percentile "
       "bootstrap resampling scenes within each level; negative = the advantage of A grows with occlusion.\n\n"
    << "| level | scenes | occlusion | B (mm) | A - B (mm), 95 % | relative |\n|---|---|---|---|---|---|\n";
  for (const auto& lv : r.levels) {
    o << "| " << lv.difficulty << " | " << lv.scenes << " | " << fmt(lv.occlusion, 3) << " | " << fmt(1e3 * lv.cd_b, 2)
      << " | " << fmt(1e3 * lv.diff.mean, 2) << " [" << fmt(1e3 * lv.diff.lo, 2) << ", " << fmt(1e3 * lv.diff.hi, 2)
      << "] | " << (lv.cd_b > 0.0 ? pct(lv.diff.mean / lv.cd_b, 1) : std::string("-")) << " |\n";
  }
  o << "\nSlope: **" << fmt(r.slope.mean, 2) << " mm per unit occlusion [" << fmt(r.slope.lo, 2) << ", "
    << fmt(r.slope.hi, 2) << "]** (intercept " << fmt(r.fit.intercept, 2) << " mm), " << r.occlusion.size()
    << " scenes.\n\n";
  return o.str();
}

}  // namespace clutterest_experiment
