// Per-row statistics, paired differences, the trade-off curve and the uncertainty diagnostics
// of a sweep (aggregate.hpp).
#include "clutterest_experiment/aggregate.hpp"

#include <algorithm>

#include "clutterest/eval/rank_statistics.hpp"
#include "clutterest_experiment/names.hpp"
#include "clutterest_experiment/prefix_rule.hpp"

namespace clutterest_experiment {

void Stats::add(const Outcome& o, const std::vector<double>& visible_start) {
  ++scenes;
  clutterest::SceneSum sc;
  for (std::size_t i = 0; i < o.after.size(); ++i) {
    cd_before += o.before[i];
    cd += o.after[i];
    cd_sq += o.after_sq[i];
    better += o.after[i] < o.before[i] - kBetterTolerance ? 1.0 : 0.0;
    sc.sum += o.after[i];
    sc.count += 1.0;
    if (std::isfinite(o.isolated[i])) {
      isolated += o.isolated[i];
      ++isolated_n;
    }
    if (i < o.floor.size() && std::isfinite(o.floor[i])) {
      floor += o.floor[i];
      ++floor_n;
    }
    if (i >= o.visible_start.size() || o.visible_start[i]) {
      seen_cd += o.after[i];
      ++seen_n;
    }
  }
  per_scene.push_back(sc);
  visible.insert(visible.end(), visible_start.begin(), visible_start.end());
  objects += o.after.size();
  motions += o.motions;
  executed += o.executed;
  off_table += o.off_table;
}

std::vector<double> start_visibility(const EpisodeRecord& rec, const Outcome& o) {
  std::vector<double> v;
  for (int k : o.objects) v.push_back(rec.steps.front().objects[static_cast<std::size_t>(k)].visible_fraction);
  return v;
}

std::vector<Row> aggregate(const SweepData& d, const std::vector<std::string>& methods, int total) {
  std::vector<Row> rows;
  for (const auto& diff : difficulties_in(d)) {
    const auto& scenes = d.episodes.at(diff);
    for (const auto& m : methods) {
      for (float t : d.thresholds) {
        Row r{diff, m, t, {}};
        for (const auto& [scene, eps] : scenes) {
          const EpisodeRecord* rec = record_of(eps, m, t);
          if (rec) {
            const Outcome oc = scene_outcome(*rec, m, t, total);
            r.stats.add(oc, start_visibility(*rec, oc));
          }
        }
        if (r.stats.scenes > 0) rows.push_back(r);
      }
    }
  }
  // Table I of the paper pools random clutter of 10-20 objects: easy + normal + hard.
  for (const auto& m : methods) {
    for (float t : d.thresholds) {
      Row r{"pooled", m, t, {}};
      for (const auto& diff : pooled_of("pooled")) {
        if (!d.episodes.count(diff)) continue;
        for (const auto& [scene, eps] : d.episodes.at(diff)) {
          const EpisodeRecord* rec = record_of(eps, m, t);
          if (!rec) continue;
          const Outcome oc = scene_outcome(*rec, m, t, total);
          r.stats.add(oc, start_visibility(*rec, oc));
        }
      }
      if (r.stats.scenes > 0) rows.push_back(r);
    }
  }
  return rows;
}

clutterest::Interval paired_cd(const SweepData& d, const std::string& column, const std::string& a,
                               const std::string& b, float threshold, int total) {
  std::vector<clutterest::SceneSum> sa, sb;
  for (const auto& diff : pooled_of(column)) {
    if (!d.episodes.count(diff)) continue;
    for (const auto& [scene, eps] : d.episodes.at(diff)) {
      const EpisodeRecord* ra = record_of(eps, a, threshold);
      const EpisodeRecord* rb = record_of(eps, b, threshold);
      if (!ra || !rb) continue;
      Stats x, y;
      x.add(scene_outcome(*ra, a, threshold, total));
      y.add(scene_outcome(*rb, b, threshold, total));
      sa.push_back(x.per_scene.front());
      sb.push_back(y.per_scene.front());
    }
  }
  return clutterest::bootstrap_paired_difference(sa, sb, 20240611u);
}

std::vector<std::string> paired_columns(const std::vector<std::string>& diffs) {
  std::vector<std::string> cols;
  if (std::any_of(diffs.begin(), diffs.end(),
                  [](const std::string& x) { return x == "easy" || x == "normal" || x == "hard"; }))
    cols.push_back("pooled");
  cols.insert(cols.end(), diffs.begin(), diffs.end());
  return cols;
}

std::vector<CurvePoint> tradeoff(const SweepData& d, const std::vector<std::string>& methods, int total) {
  std::vector<CurvePoint> out;
  const float t0 = d.thresholds.front();
  for (const auto& diff : difficulties_in(d)) {
    for (const auto& m : methods) {
      if (m == "baseline") continue;
      if (method_threshold_rule(m) == ThresholdRule::dependent) continue;
      for (int k = 0; k <= total; ++k) {
        CurvePoint p{diff, m, k, {}};
        for (const auto& [scene, eps] : d.episodes.at(diff)) {
          const EpisodeRecord* rec = record_of(eps, m, t0);
          if (rec) p.stats.add(outcome_at(*rec, t0, std::min(k, rec->total)));
        }
        if (p.stats.scenes > 0) out.push_back(p);
      }
    }
  }
  return out;
}

UncertaintyDiagnostics uncertainty_diagnostics(const SweepData& d, const std::string& column) {
  std::vector<double> u, cd, u_visible;
  std::vector<bool> occluded;
  UncertaintyDiagnostics out;
  for (const auto& diff : pooled_of(column)) {
    if (!d.episodes.count(diff)) continue;
    for (const auto& [scene, eps] : d.episodes.at(diff)) {
      const EpisodeFile* f = nullptr;
      for (const auto& [name, e] : eps)
        if (!f || e.record.method == "baseline") f = &e;
      if (!f || f->record.steps.empty()) continue;
      for (const ObjectStep& o : f->record.steps.front().objects) {
        if (!o.visible || !std::isfinite(o.uncertainty) || !std::isfinite(o.cd) || !std::isfinite(o.visible_fraction))
          continue;
        u.push_back(o.uncertainty);
        cd.push_back(o.cd);
        occluded.push_back(o.visible_fraction < 0.5);
        if (o.visible_fraction >= 0.9) u_visible.push_back(o.uncertainty);
      }
    }
  }
  std::size_t fell = 0;
  for (const auto& diff : pooled_of(column)) {
    if (!d.episodes.count(diff)) continue;
    for (const auto& [scene, eps] : d.episodes.at(diff)) {
      for (const auto& [name, e] : eps) {
        const auto& st = e.record.steps;
        for (std::size_t s = 0; s + 1 < st.size(); ++s) {
          for (std::size_t k = 0; k < st[s].objects.size() && k < st[s + 1].objects.size(); ++k) {
            const ObjectStep &a = st[s].objects[k], &b = st[s + 1].objects[k];
            if (!a.visible || !b.visible || !(b.visible_fraction - a.visible_fraction >= 0.2)) continue;
            if (!std::isfinite(a.uncertainty) || !std::isfinite(b.uncertainty)) continue;
            ++out.revealed;
            fell += b.uncertainty < a.uncertainty;
          }
        }
      }
    }
  }
  if (out.revealed) out.revealed_fell = static_cast<double>(fell) / static_cast<double>(out.revealed);
  out.objects = u.size();
  out.occluded = static_cast<std::size_t>(std::count(occluded.begin(), occluded.end(), true));
  out.visible = u_visible.size();
  if (u.empty()) return out;
  out.spearman_cd = clutterest::spearman(u, cd);
  out.auroc_occluded = clutterest::auroc(u, occluded);
  out.median_visible = clutterest::median(u_visible);
  return out;
}

std::optional<PairedScene> paired_scene(const std::map<std::string, EpisodeFile>& eps, const std::string& a,
                                        const std::string& b, float threshold, int k) {
  const EpisodeRecord* ra = record_of(eps, a, threshold);
  const EpisodeRecord* rb = record_of(eps, b, threshold);
  if (!ra || !rb) return std::nullopt;
  PairedScene p;
  p.ra = ra;
  p.oa = scene_outcome(*ra, a, threshold, k);
  p.ob = scene_outcome(*rb, b, threshold, k);
  Stats x, y;
  x.add(p.oa);
  y.add(p.ob);
  p.sa = x.per_scene.front();
  p.sb = y.per_scene.front();
  return p;
}

}  // namespace clutterest_experiment
