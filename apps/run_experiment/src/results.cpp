// results.json, uncertainty.json and the CSV files of a sweep (results.hpp).
#include "clutterest_experiment/results.hpp"

#include <algorithm>
#include <iomanip>
#include <sstream>

#include "clutterest_experiment/names.hpp"

namespace clutterest_experiment {

json rows_json(const SweepData& d, const std::vector<Row>& rows, int total) {
  auto interval_json = [](const clutterest::Interval& iv) {
    return json{{"mean", number_or_null(iv.mean)}, {"lo", number_or_null(iv.lo)}, {"hi", number_or_null(iv.hi)}};
  };
  json a = json::array();
  for (const Row& r : rows) {
    const Stats& s = r.stats;
    a.push_back({{"difficulty", r.difficulty},
                 {"method", r.method},
                 {"threshold", r.threshold},
                 {"scenes", s.scenes},
                 {"cd_mean", number_or_null(s.cd_mean())},
                 {"cd_sq_mean", number_or_null(s.cd_sq_mean())},
                 {"better_rate", number_or_null(s.better_rate())},
                 {"motions", number_or_null(s.motions_mean())},
                 {"objects", s.objects},
                 {"cd_before_mean", number_or_null(s.cd_before_mean())},
                 {"cd_isolated_mean", number_or_null(s.isolated_mean())},
                 {"cd_visible_mean", number_or_null(s.visible_cd_mean())},
                 {"cd_floor_mean", number_or_null(s.floor_mean())},
                 {"cd_ci_lo", number_or_null(s.cd_interval().lo)},
                 {"cd_ci_hi", number_or_null(s.cd_interval().hi)},
                 {"visible_fraction_mean", number_or_null(s.visibility().mean)},
                 {"visible_below_025", number_or_null(s.visibility().share_below)},
                 {"executed", number_or_null(s.executed_mean())},
                 {"off_table", s.off_table}});
    if (r.method != "baseline") {
      a.back()["cd_minus_baseline"] =
          interval_json(paired_cd(d, r.difficulty, r.method, "baseline", r.threshold, total));
      if (r.method != "random")
        a.back()["cd_minus_random"] = interval_json(paired_cd(d, r.difficulty, r.method, "random", r.threshold, total));
      const std::string twin = memory_twin(r.method);
      if (!twin.empty() && std::any_of(rows.begin(), rows.end(), [&](const Row& x) { return x.method == twin; })) {
        a.back()["memory_twin"] = twin;
        a.back()["cd_minus_twin"] = interval_json(paired_cd(d, r.difficulty, r.method, twin, r.threshold, total));
      }
    }
  }
  return a;
}

json uncertainty_json(const SweepData& d) {
  json j = json::object();
  std::vector<std::string> cols = difficulties_in(d);
  cols.push_back("pooled");
  for (const auto& c : cols) {
    const UncertaintyDiagnostics u = uncertainty_diagnostics(d, c);
    if (u.objects == 0) continue;
    j[c] = {{"objects", u.objects},
            {"occluded", u.occluded},
            {"visible", u.visible},
            {"spearman_cd", number_or_null(u.spearman_cd)},
            {"auroc_occluded", number_or_null(u.auroc_occluded)},
            {"median_visible", number_or_null(u.median_visible)},
            {"revealed", u.revealed},
            {"revealed_uncertainty_fell", number_or_null(u.revealed_fell)}};
  }
  return j;
}

std::string scenes_csv(const SweepData& d, const std::vector<std::string>& methods, int total) {
  std::ostringstream o;
  o << std::setprecision(9);
  o << "difficulty,scene,scene_seed,method,threshold,objects,excluded,cd_before,cd_after,cd_sq_before,cd_sq_after,"
       "better_rate,motions,executed,off_table,episode_seconds,physics_seconds,visible_fraction_mean,"
       "visible_below_025,scene_cd_before,scene_cd_after,cd_floor\n";
  for (const auto& diff : difficulties_in(d)) {
    for (const auto& [scene, eps] : d.episodes.at(diff)) {
      for (const auto& m : methods) {
        for (float t : d.thresholds) {
          const EpisodeRecord* rec = record_of(eps, m, t);
          if (!rec) continue;
          const Outcome oc = scene_outcome(*rec, m, t, total);
          Stats s;
          s.add(oc, start_visibility(*rec, oc));
          double bsq = 0.0;
          for (double x : oc.before_sq) bsq += x;
          const auto& f = eps.begin()->second;
          o << diff << ',' << scene << ',' << f.scene_seed << ',' << m << ',' << t << ',' << s.objects << ','
            << (rec->num_objects() - rec->num_evaluated()) << ',' << s.cd_before_mean() << ',' << s.cd_mean() << ','
            << bsq / s.n() << ',' << s.cd_sq_mean() << ',' << s.better_rate() << ',' << oc.motions << ',' << oc.executed
            << ',' << oc.off_table << ',' << (m == "baseline" ? 0.0 : rec->wall_seconds) << ','
            << (m == "baseline" ? 0.0 : rec->physics_seconds) << ',' << s.visibility().mean << ','
            << s.visibility().share_below << ',' << rec->steps.front().scene_cd << ','
            << rec->steps[static_cast<std::size_t>(oc.stop)].scene_cd << ',' << s.floor_mean() << '\n';
        }
      }
    }
  }
  return o.str();
}

std::string objects_csv(const SweepData& d, const std::vector<std::string>& methods, int total) {
  std::ostringstream o;
  o << std::setprecision(9);
  o << "difficulty,scene,method,threshold,object,name,category,step,state,visible_fraction,cd,cd_sq,off_table,"
       "uncertainty\n";
  for (const auto& diff : difficulties_in(d)) {
    for (const auto& [scene, eps] : d.episodes.at(diff)) {
      for (const auto& m : methods) {
        for (float t : d.thresholds) {
          const EpisodeRecord* rec = record_of(eps, m, t);
          if (!rec) continue;
          const Outcome oc = scene_outcome(*rec, m, t, total);
          for (int j = 0; j <= oc.stop; ++j) {
            const StepRecord& st = rec->steps[static_cast<std::size_t>(j)];
            for (int kk : oc.objects) {
              const std::size_t k = static_cast<std::size_t>(kk);
              const ObjectStep& ob = st.objects[k];
              o << diff << ',' << scene << ',' << m << ',' << t << ',' << k << ',' << rec->names[k] << ','
                << rec->categories[k] << ',' << j << ',' << clutterest::to_string(ob.state) << ','
                << ob.visible_fraction << ',' << ob.cd << ',' << ob.cd_sq << ',' << (ob.off_table ? 1 : 0) << ','
                << ob.uncertainty << '\n';
            }
          }
        }
      }
    }
  }
  return o.str();
}

std::string tradeoff_csv(const std::vector<CurvePoint>& pts) {
  std::ostringstream o;
  o << std::setprecision(9);
  o << "difficulty,method,budget,scenes,motions,cd_mean,cd_sq_mean,better_rate\n";
  for (const auto& p : pts)
    o << p.difficulty << ',' << p.method << ',' << p.budget << ',' << p.stats.scenes << ',' << p.stats.motions_mean()
      << ',' << p.stats.cd_mean() << ',' << p.stats.cd_sq_mean() << ',' << p.stats.better_rate() << '\n';
  return o.str();
}

}  // namespace clutterest_experiment
