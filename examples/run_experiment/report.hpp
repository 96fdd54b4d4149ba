#pragma once
// Aggregation and reports of a sweep (sweep.hpp): results.json (one row per difficulty, method and
// threshold), CSV per scene and method, per object, the accuracy-efficiency trade-off, a markdown
// table in the layout of the paper's Tables I and II, and gnuplot figures (Fig. 7: CD and better
// rate by difficulty; Fig. 9: per challenging scene; CD against motions).
//
// Statistics (the paper's Sec. IV): per row, pooled over the evaluated objects (every object on
// the table at step 0, eval/scoring.hpp) of all its scenes
//   cd_mean          mean Chamfer distance (m) after the interactions (the stop step), with its
//                    95 % bootstrap interval over scenes (cd_ci_lo, cd_ci_hi; eval/statistics.hpp)
//   cd_visible_mean  the same over the objects visible at step 0 only (no penalty in it)
//   cd_floor_mean    the oracle floor of those objects (two samplings of the truth)
//   cd_sq_mean       mean of the squared-distance Chamfer variant (m^2)
//   better_rate      share of objects whose CD dropped by more than 0.1 mm, Eq. (10)
//   motions          mean pushes per scene
//   visible_fraction mean visible fraction at step 0, and the share of objects below 0.25
//   cd_minus_baseline, cd_minus_random  paired differences of cd_mean on the same scenes, with
//                    their 95 % bootstrap intervals (the scenes resampled together)
// Baseline is step 0 (no push): after = before, better rate 0, 0 motions.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clutterest/eval/occlusion.hpp"
#include "clutterest/eval/rank_statistics.hpp"
#include "clutterest/eval/scoring.hpp"
#include "clutterest/eval/statistics.hpp"
#include "clutterest_app/atomic_file.hpp"
#include "clutterest_app/json.hpp"
#include "episode.hpp"
#include "sweep.hpp"

namespace clutterest_experiment {

/// All episodes of a sweep, by difficulty and scene.
struct SweepData {
  json config;                          ///< config.json of the (first) source directory
  std::vector<float> thresholds;
  std::string key;
  /// [difficulty][scene][method or method_tX] -> episode
  std::map<std::string, std::map<int, std::map<std::string, EpisodeFile>>> episodes;
  std::vector<std::string> warnings;
};

inline std::string record_name(const EpisodeFile& f) {
  if (f.record.rule != ThresholdRule::dependent) return f.record.method;
  char t[32];
  std::snprintf(t, sizeof t, "_t%.4f", static_cast<double>(f.record.threshold));
  return f.record.method + t;
}

/// Reads the episodes under each directory's episodes/ (all must share the run key). When `into`
/// is not empty, files not yet there are copied into <into>/episodes (the merge step).
inline SweepData load_sweep(const std::vector<std::string>& dirs, const std::string& into = "") {
  CLUTTEREST_CHECK(!dirs.empty(), "merge: no input directory");
  SweepData d;
  for (const std::string& dir : dirs) {
    const fs::path cfg_path = fs::path(dir) / "config.json";
    CLUTTEREST_CHECK(fs::is_regular_file(cfg_path), "'" + dir + "' has no config.json (not a sweep output)");
    const json cfg = clutterest_app::read_json_file(cfg_path.string());
    const std::string key = cfg.value("key", "");
    if (d.key.empty()) {
      d.key = key;
      d.config = cfg;
      d.thresholds = cfg.at("thresholds").get<std::vector<float>>();
      if (!into.empty() && !fs::exists(fs::path(into) / "config.json")) {
        fs::create_directories(into);
        clutterest_app::write_text_atomic((fs::path(into) / "config.json").string(), cfg.dump(2) + "\n");
      }
    }
    CLUTTEREST_CHECK(key == d.key, "'" + dir + "' was run with another configuration (key " + key +
                                       ", expected " + d.key + ")");
    CLUTTEREST_CHECK(cfg.at("thresholds").get<std::vector<float>>() == d.thresholds,
                     "'" + dir + "' has other thresholds than the first directory");
    const fs::path root = fs::path(dir) / "episodes";
    if (!fs::is_directory(root)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
      if (e.is_regular_file() && e.path().extension() == ".json" && e.path().filename().string()[0] != '.')
        files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& p : files) {
      EpisodeFile f = read_episode(p.string());
      CLUTTEREST_CHECK(f.key == d.key, "episode '" + p.string() + "' has run key " + f.key +
                                           ", the sweep's is " + d.key);
      if (!into.empty()) {
        const fs::path target = fs::path(into) / fs::relative(p, dir);
        if (!fs::exists(target) || !fs::equivalent(target, p)) {
          fs::create_directories(target.parent_path());
          std::ifstream in(p, std::ios::binary);
          std::stringstream ss;
          ss << in.rdbuf();
          clutterest_app::write_text_atomic(target.string(), ss.str());
        }
      }
      const std::string name = record_name(f);
      d.episodes[f.difficulty][f.scene][name] = std::move(f);
    }
  }
  // Consistency: every memoryless method of a scene starts from the same step 0 (a memory
  // method estimates step 0 from its voxel-filtered first view: close to, not equal to, it).
  for (const auto& [diff, scenes] : d.episodes) {
    for (const auto& [scene, methods] : scenes) {
      const EpisodeFile* ref = nullptr;
      for (const auto& [name, f] : methods) {
        if (uses_memory(f.record.method)) continue;
        if (!ref) {
          ref = &f;
          continue;
        }
        const auto& a = ref->record.steps.front().objects;
        const auto& b = f.record.steps.front().objects;
        bool same = a.size() == b.size() && ref->record.evaluated == f.record.evaluated;
        for (std::size_t k = 0; same && k < a.size(); ++k)
          same = (std::isnan(a[k].cd) && std::isnan(b[k].cd)) || a[k].cd == b[k].cd;
        if (!same)
          d.warnings.push_back(diff + " scene " + std::to_string(scene) + ": step 0 of '" + name +
                               "' differs from '" + ref->record.method + "' (non-deterministic world?)");
      }
    }
  }
  return d;
}

/// The baseline episode of a scene: its own, or any method's (step 0 is shared).
inline const EpisodeRecord* baseline_of(const std::map<std::string, EpisodeFile>& methods) {
  const auto it = methods.find("baseline");
  if (it != methods.end()) return &it->second.record;
  for (const auto& [name, f] : methods)  // step 0 of a memoryless method is the baseline
    if (!uses_memory(f.record.method)) return &f.record;
  return nullptr;
}

/// One method's episode of a scene at a threshold (nullptr when not run).
inline const EpisodeRecord* record_of(const std::map<std::string, EpisodeFile>& methods,
                                      const std::string& method, float threshold) {
  if (method == "baseline") return baseline_of(methods);
  const auto it = methods.find(method);
  if (it != methods.end()) return &it->second.record;
  for (const auto& [name, f] : methods)
    if (f.record.method == method && f.record.threshold == threshold) return &f.record;
  return nullptr;
}

/// The outcome of `method` on a scene at `threshold` and `total` (Baseline: no push).
inline Outcome scene_outcome(const EpisodeRecord& rec, const std::string& method, float threshold, int total) {
  if (method == "baseline") {
    Outcome o = outcome_at(rec, rec.threshold, 0);
    return o;
  }
  return outcome_at(rec, threshold, std::min(total, rec.total));
}

/// Pooled statistics of several scene outcomes.
struct Stats {
  static constexpr double kBetterTolerance = clutterest::ScoringSettings{}.better_tolerance;
  int scenes = 0;
  std::size_t objects = 0;
  double cd_before = 0.0, cd = 0.0, cd_sq = 0.0, better = 0.0, motions = 0.0, executed = 0.0;
  double isolated = 0.0, floor = 0.0, seen_cd = 0.0;
  std::size_t isolated_n = 0, floor_n = 0, seen_n = 0;
  int off_table = 0;
  std::vector<clutterest::SceneSum> per_scene;  ///< CD after, per scene (intervals)
  std::vector<double> visible;                  ///< visible fraction at step 0, per object

  void add(const Outcome& o, const std::vector<double>& visible_start = {}) {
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
  double n() const { return objects ? static_cast<double>(objects) : std::nan(""); }
  double cd_mean() const { return cd / n(); }
  double cd_sq_mean() const { return cd_sq / n(); }
  double cd_before_mean() const { return cd_before / n(); }
  /// Mean CD of the objects estimated alone (over those with a score).
  double isolated_mean() const { return isolated_n ? isolated / static_cast<double>(isolated_n) : std::nan(""); }
  double floor_mean() const { return floor_n ? floor / static_cast<double>(floor_n) : std::nan(""); }
  double visible_cd_mean() const { return seen_n ? seen_cd / static_cast<double>(seen_n) : std::nan(""); }
  clutterest::Interval cd_interval() const { return clutterest::bootstrap_pooled_mean(per_scene, 20240607u); }
  clutterest::OcclusionSummary visibility() const { return clutterest::summarize_visibility(visible, 0.25); }
  double better_rate() const { return better / n(); }
  double motions_mean() const { return scenes ? motions / scenes : std::nan(""); }
  double executed_mean() const { return scenes ? executed / scenes : std::nan(""); }
};

/// Per evaluated object of `o`: its visible fraction at step 0.
inline std::vector<double> start_visibility(const EpisodeRecord& rec, const Outcome& o) {
  std::vector<double> v;
  for (int k : o.objects) v.push_back(rec.steps.front().objects[static_cast<std::size_t>(k)].visible_fraction);
  return v;
}

struct Row {
  std::string difficulty, method;
  float threshold = 0.0f;
  Stats stats;
};

/// Methods present in the data, in the canonical order (baseline first when any episode exists).
inline std::vector<std::string> methods_in(const SweepData& d, const std::vector<std::string>& wanted) {
  std::set<std::string> present;
  for (const auto& [diff, scenes] : d.episodes)
    for (const auto& [scene, methods] : scenes)
      for (const auto& [name, f] : methods) present.insert(f.record.method);
  std::vector<std::string> out;
  for (const auto& m : all_methods()) {
    if (std::find(wanted.begin(), wanted.end(), m) == wanted.end()) continue;
    if (m == "baseline" ? !present.empty() : present.count(m) > 0) out.push_back(m);
  }
  return out;
}

inline std::vector<std::string> difficulties_in(const SweepData& d) {
  std::vector<std::string> out;
  for (const auto& x : all_difficulties())
    if (d.episodes.count(x)) out.push_back(x);
  return out;
}

/// The scene difficulties a table column pools ("pooled": Table I's 10-20 objects).
inline std::vector<std::string> pooled_of(const std::string& column) {
  if (column == "pooled") return {"easy", "normal", "hard"};
  return {column};
}

/// One row per (difficulty, method, threshold).
inline std::vector<Row> aggregate(const SweepData& d, const std::vector<std::string>& methods, int total) {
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

/// Paired difference a - b of the pooled CD after the interactions, over the scenes where both
/// ran, with its 95 % bootstrap interval (the scenes resampled together; eval/statistics.hpp).
inline clutterest::Interval paired_cd(const SweepData& d, const std::string& column, const std::string& a,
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

/// The columns of the paired tables: "pooled" (when a bin difficulty ran), then each difficulty.
inline std::vector<std::string> paired_columns(const std::vector<std::string>& diffs) {
  std::vector<std::string> cols;
  if (std::any_of(diffs.begin(), diffs.end(), [](const std::string& x) { return x == "easy" || x == "normal" || x == "hard"; }))
    cols.push_back("pooled");
  cols.insert(cols.end(), diffs.begin(), diffs.end());
  return cols;
}


/// results.json: one object per row; non-baseline rows carry the paired CD differences against
/// baseline and random on the same scenes (m, with the 95 % interval).
inline json rows_json(const SweepData& d, const std::vector<Row>& rows, int total) {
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
      a.back()["cd_minus_baseline"] = interval_json(paired_cd(d, r.difficulty, r.method, "baseline", r.threshold, total));
      if (r.method != "random")
        a.back()["cd_minus_random"] = interval_json(paired_cd(d, r.difficulty, r.method, "random", r.threshold, total));
    }
  }
  return a;
}

/// How well the step-0 uncertainty predicts error and occlusion (docs/uncertainty.md), per
/// difficulty over the objects estimated at step 0 of every scene's baseline episode (the first
/// method's when there is no baseline): Spearman's rho of the object's mean uncertainty against
/// its CD, the AUROC of the uncertainty for "visible fraction < 0.5", and the median uncertainty
/// of the objects at least 0.9 visible.
struct UncertaintyDiagnostics {
  std::size_t objects = 0, occluded = 0, visible = 0;
  double spearman_cd = std::nan(""), auroc_occluded = std::nan(""), median_visible = std::nan("");
  /// Over every push of every episode: objects estimated before and after it whose visible
  /// fraction rose by >= 0.2, and the share of them whose uncertainty fell.
  std::size_t revealed = 0;
  double revealed_fell = std::nan("");
};

inline UncertaintyDiagnostics uncertainty_diagnostics(const SweepData& d, const std::string& column) {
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

/// uncertainty.json: the diagnostics per difficulty (and pooled).
inline json uncertainty_json(const SweepData& d) {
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

// ---- formatting helpers ----

inline std::string fmt(double x, int prec) {
  if (!std::isfinite(x)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, x);
  return b;
}
inline std::string pct(double x, int prec = 1) { return std::isfinite(x) ? fmt(100.0 * x, prec) + " %" : "-"; }

/// One cell "mean [lo, hi]" (mm) of paired_cd, or "-" when a method did not run.
inline std::string paired_cell(const SweepData& d, const std::vector<std::string>& methods, const std::string& column,
                               const char* a, const char* b, float threshold, int total) {
  if (std::find(methods.begin(), methods.end(), a) == methods.end() ||
      std::find(methods.begin(), methods.end(), b) == methods.end())
    return "-";
  const clutterest::Interval iv = paired_cd(d, column, a, b, threshold, total);
  if (!std::isfinite(iv.mean)) return "-";
  return fmt(1e3 * iv.mean, 2) + " [" + fmt(1e3 * iv.lo, 2) + ", " + fmt(1e3 * iv.hi, 2) + "]";
}
inline std::string thr(float t) { return fmt(t, 2); }

inline const Row* find_row(const std::vector<Row>& rows, const std::string& diff, const std::string& m, float t) {
  for (const Row& r : rows)
    if (r.difficulty == diff && r.method == m && r.threshold == t) return &r;
  return nullptr;
}

/// Relative CD reduction of `a` against `b`: (b - a) / b.
inline double reduction(double a, double b) { return b > 0.0 ? (b - a) / b : std::nan(""); }

// ---- CSV ----

inline std::string scenes_csv(const SweepData& d, const std::vector<std::string>& methods, int total) {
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
            << bsq / s.n() << ',' << s.cd_sq_mean() << ',' << s.better_rate() << ',' << oc.motions << ','
            << oc.executed << ',' << oc.off_table << ',' << (m == "baseline" ? 0.0 : rec->wall_seconds) << ','
            << (m == "baseline" ? 0.0 : rec->physics_seconds) << ',' << s.visibility().mean << ','
            << s.visibility().share_below << ',' << rec->steps.front().scene_cd << ','
            << rec->steps[static_cast<std::size_t>(oc.stop)].scene_cd << ',' << s.floor_mean() << '\n';
        }
      }
    }
  }
  return o.str();
}

/// One row per evaluated object and step up to the stop step: state, visible fraction, CD, and
/// its estimate's mean uncertainty (nan when it had none).
inline std::string objects_csv(const SweepData& d, const std::vector<std::string>& methods, int total) {
  std::ostringstream o;
  o << std::setprecision(9);
  o << "difficulty,scene,method,threshold,object,name,category,step,state,visible_fraction,cd,cd_sq,off_table,uncertainty\n";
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

/// CD after k pushes (k = 0..total) at the lowest threshold: the trade-off curve (prefix rule).
struct CurvePoint {
  std::string difficulty, method;
  int budget = 0;
  Stats stats;
};
inline std::vector<CurvePoint> tradeoff(const SweepData& d, const std::vector<std::string>& methods, int total) {
  std::vector<CurvePoint> out;
  const float t0 = d.thresholds.front();
  for (const auto& diff : difficulties_in(d)) {
    for (const auto& m : methods) {
      if (m == "baseline") continue;
      if (make_strategy(m).rule() == ThresholdRule::dependent) continue;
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

inline std::string tradeoff_csv(const std::vector<CurvePoint>& pts) {
  std::ostringstream o;
  o << std::setprecision(9);
  o << "difficulty,method,budget,scenes,motions,cd_mean,cd_sq_mean,better_rate\n";
  for (const auto& p : pts)
    o << p.difficulty << ',' << p.method << ',' << p.budget << ',' << p.stats.scenes << ','
      << p.stats.motions_mean() << ',' << p.stats.cd_mean() << ',' << p.stats.cd_sq_mean() << ','
      << p.stats.better_rate() << '\n';
  return o.str();
}

// ---- markdown (the layout of the paper's Tables I and II) ----

inline std::string tables_markdown(const SweepData& d, const std::vector<Row>& rows,
                                   const std::vector<std::string>& methods, int total,
                                   const std::vector<CurvePoint>& curve) {
  std::ostringstream o;
  const std::vector<std::string> diffs = difficulties_in(d);
  std::vector<std::string> random_diffs;
  for (const auto& x : diffs)
    if (x != "challenging") random_diffs.push_back(x);

  auto table1 = [&](const std::vector<std::string>& cols, const std::string& title) {
    o << "### " << title << "\n\n";
    o << "CD: mean Chamfer distance after the interactions (mm) over every object on the table at the "
         "start (hidden ones pay the missing-object penalty), with its 95 % bootstrap interval over scenes; "
         "CD²: mean squared distance (mm²; 1 mm² = 0.01 x 1e-4 m², the unit of PyTorch-style chamfer "
         "losses); BR: better rate (Eq. (10), a drop of more than 0.1 mm); M: mean motions (pushes per "
         "scene); ΔCD, ΔCD²: reduction against Baseline in each convention.\n\n";
    o << "| Method | Threshold |";
    for (const auto& c : cols) o << ' ' << c << " CD | CD² | BR | M | ΔCD | ΔCD² |";
    o << "\n|---|---|";
    for (std::size_t i = 0; i < cols.size(); ++i) o << "---|---|---|---|---|---|";
    o << '\n';
    for (const auto& m : methods) {
      for (float t : d.thresholds) {
        if (m == "baseline" && t != d.thresholds.front()) continue;  // threshold-free
        o << "| " << method_label(m) << " | " << (m == "baseline" ? std::string("any") : thr(t)) << " |";
        for (const auto& c : cols) {
          const Row* r = find_row(rows, c, m, t);
          const Row* b = find_row(rows, c, "baseline", t);
          if (!r) {
            o << " - | - | - | - | - | - |";
            continue;
          }
          const double red = b ? reduction(r->stats.cd_mean(), b->stats.cd_mean()) : std::nan("");
          const double red_sq = b ? reduction(r->stats.cd_sq_mean(), b->stats.cd_sq_mean()) : std::nan("");
          const clutterest::Interval ci = r->stats.cd_interval();
          o << ' ' << fmt(1e3 * r->stats.cd_mean(), 2) << " [" << fmt(1e3 * ci.lo, 2) << ", " << fmt(1e3 * ci.hi, 2)
            << "] | " << fmt(1e6 * r->stats.cd_sq_mean(), 1) << " | "
            << (m == "baseline" ? std::string("-") : pct(r->stats.better_rate())) << " | "
            << fmt(r->stats.motions_mean(), 2) << " | " << (m == "baseline" ? std::string("-") : pct(red)) << " | "
            << (m == "baseline" ? std::string("-") : pct(red_sq)) << " |";
        }
        o << '\n';
      }
    }
    // Two references: every object estimated alone at its step-0 pose (what occlusion costs the
    // estimator) and the oracle floor of the metric (two samplings of the truth).
    o << "| *alone at its step-0 pose (cost of occlusion)* | - |";
    for (const auto& c : cols) {
      const Row* b = find_row(rows, c, "baseline", d.thresholds.front());
      if (!b || !std::isfinite(b->stats.isolated_mean())) {
        o << " - | - | - | - | - | - |";
        continue;
      }
      o << ' ' << fmt(1e3 * b->stats.isolated_mean(), 2) << " | - | - | - | "
        << pct(reduction(b->stats.isolated_mean(), b->stats.cd_mean())) << " | - |";
    }
    o << "\n| *oracle floor* | - |";
    for (const auto& c : cols) {
      const Row* b = find_row(rows, c, "baseline", d.thresholds.front());
      o << ' ' << (b ? fmt(1e3 * b->stats.floor_mean(), 2) : std::string("-")) << " | - | - | - | - | - |";
    }
    o << "\n| *visible fraction at the start (mean / share < 0.25)* | - |";
    for (const auto& c : cols) {
      const Row* b = find_row(rows, c, "baseline", d.thresholds.front());
      o << ' ' << (b ? fmt(b->stats.visibility().mean, 2) + " / " + pct(b->stats.visibility().share_below, 0) : std::string("-"))
        << " | - | - | - | - | - |";
    }
    o << "\n\n";
  };
  if (!random_diffs.empty()) {
    std::vector<std::string> cols;
    if (std::find(random_diffs.begin(), random_diffs.end(), "sparse") == random_diffs.end() || random_diffs.size() > 1) cols.push_back("pooled");
    for (const auto& x : random_diffs) cols.push_back(x);
    table1(cols, "Table I: random clutter, pooled over easy 10 / normal 15 / hard 20 objects as in the paper");
  }
  if (std::find(diffs.begin(), diffs.end(), "challenging") != diffs.end()) {
    table1({"challenging"}, "Table I (cont.): challenging scenes (20 objects, narrow drop region)");
    // Table II: per challenging scene.
    const auto& scenes = d.episodes.at("challenging");
    o << "### Table II: challenging scenes, one column per scene (CD in mm / better rate / motions)\n\n";
    o << "| Method | Threshold |";
    for (const auto& [scene, eps] : scenes) o << " S" << scene + 1 << " |";
    o << " mean |\n|---|---|";
    for (std::size_t i = 0; i <= scenes.size(); ++i) o << "---|";
    o << '\n';
    for (const auto& m : methods) {
      for (float t : d.thresholds) {
        if (m == "baseline" && t != d.thresholds.front()) continue;
        o << "| " << method_label(m) << " | " << (m == "baseline" ? std::string("any") : thr(t)) << " |";
        for (const auto& [scene, eps] : scenes) {
          const EpisodeRecord* rec = record_of(eps, m, t);
          if (!rec) {
            o << " - |";
            continue;
          }
          Stats s;
          s.add(scene_outcome(*rec, m, t, total));
          o << ' ' << fmt(1e3 * s.cd_mean(), 2);
          if (m != "baseline") o << " / " << pct(s.better_rate(), 0) << " / " << fmt(s.motions_mean(), 0);
          o << " |";
        }
        const Row* r = find_row(rows, "challenging", m, t);
        o << ' ' << (r ? fmt(1e3 * r->stats.cd_mean(), 2) : std::string("-"));
        if (r && m != "baseline") o << " / " << pct(r->stats.better_rate(), 0) << " / " << fmt(r->stats.motions_mean(), 1);
        o << " |\n";
      }
    }
    o << '\n';
  }
  // Relative reductions (the paper's headline numbers are of this kind).
  o << "### Relative CD reductions\n\n| Difficulty | Threshold | guided vs baseline | random vs baseline | "
       "exposure vs baseline | guided vs random | exposure vs guided |\n|---|---|---|---|---|---|---|\n";
  for (const auto& diff : diffs) {
    for (float t : d.thresholds) {
      const Row* b = find_row(rows, diff, "baseline", t);
      const Row* g = find_row(rows, diff, "guided", t);
      const Row* r = find_row(rows, diff, "random", t);
      const Row* e = find_row(rows, diff, "exposure", t);
      auto red = [](const Row* a, const Row* ref) {
        return a && ref ? pct(reduction(a->stats.cd_mean(), ref->stats.cd_mean())) : std::string("-");
      };
      o << "| " << diff << " | " << thr(t) << " | " << red(g, b) << " | " << red(r, b) << " | " << red(e, b)
        << " | " << red(g, r) << " | " << red(e, g) << " |\n";
    }
  }
  o << '\n';
  // Paired differences on the same scenes (what the claim rests on): a negative value with an
  // interval below zero means the first method leaves less error than the second.
  o << "### Paired differences on the same scenes: CD (mm) of A minus B, 95 % bootstrap interval over scenes\n\n"
       "| Scenes | Threshold | guided - baseline | guided - random | guided-fig4 - random | exposure - random | random - baseline |\n"
       "|---|---|---|---|---|---|---|\n";
  {
    auto cell = [&](const std::string& c, const char* a, const char* b, float t) {
      return paired_cell(d, methods, c, a, b, t, total);
    };
    for (const auto& c : paired_columns(diffs))
      for (float t : d.thresholds)
        o << "| " << c << " | " << thr(t) << " | " << cell(c, "guided", "baseline", t) << " | "
          << cell(c, "guided", "random", t) << " | " << cell(c, "guided-fig4", "random", t) << " | "
          << cell(c, "exposure", "random", t) << " | "
          << cell(c, "random", "baseline", t) << " |\n";
  }
  o << '\n';
  o << "### Uncertainty: at step 0, Spearman's rho against CD, AUROC for \"visible < 0.5\", median of objects >= 0.9 "
       "visible; after a push that raised an object's visible fraction by >= 0.2, the share whose uncertainty fell\n\n"
       "| Scenes | Objects | < 0.5 visible | >= 0.9 visible | rho (U, CD) | AUROC | median U | revealed | U fell |\n"
       "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  {
    std::vector<std::string> cols = diffs;
    cols.push_back("pooled");
    for (const auto& c : cols) {
      const UncertaintyDiagnostics u = uncertainty_diagnostics(d, c);
      if (u.objects == 0) continue;
      o << "| " << c << " | " << u.objects << " | " << u.occluded << " | " << u.visible << " | " << fmt(u.spearman_cd, 2)
        << " | " << fmt(u.auroc_occluded, 2) << " | " << fmt(u.median_visible, 2) << " | " << u.revealed << " | "
        << pct(u.revealed_fell, 0) << " |\n";
    }
  }
  o << '\n';
  // What the world made of the pushes the checker accepted (the recorded runs, every step).
  o << "### Accepted pushes and what the arm did with them (recorded runs, all difficulties)\n\n"
       "| Method | Pushes | executed | unreachable | collision | failed | rejected | unreachable twice in a row |\n"
       "|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& m : methods) {
    if (m == "baseline") continue;
    std::map<std::string, int> n;
    int total_pushes = 0, repeated = 0;
    for (const auto& [diff, scenes] : d.episodes)
      for (const auto& [scene, eps] : scenes)
        for (const auto& [name, e] : eps) {
          if (e.record.method != m) continue;
          const auto& st = e.record.steps;
          for (std::size_t k = 0; k < st.size(); ++k) {
            if (!st[k].push) continue;
            ++total_pushes;
            ++n[st[k].status];
            if (k > 0 && st[k].status == "unreachable" && st[k - 1].status == "unreachable" && st[k - 1].push &&
                (st[k].push->start - st[k - 1].push->start).norm() < 0.01f)
              ++repeated;
          }
        }
    auto share = [&](const char* status) {
      return std::to_string(n[status]) + " (" + pct(total_pushes ? double(n[status]) / total_pushes : std::nan(""), 0) + ")";
    };
    o << "| " << m << " | " << total_pushes << " | " << share("executed") << " | " << share("unreachable") << " | "
      << share("collision") << " | " << share("failed") << " | " << share("rejected") << " | " << repeated << " |\n";
  }
  o << '\n';
  // Memory across pushes (docs/memory.md): each memory method against its memoryless twin.
  const bool any_memory = std::any_of(methods.begin(), methods.end(), [](const std::string& m) { return uses_memory(m); });
  if (any_memory) {
    o << "### Memory across pushes: CD reduction (and motions) against the same strategy without memory\n\n"
         "| Difficulty | Threshold | guided+memory vs guided | exposure+memory vs exposure | "
         "MemoryGuidedPush+memory vs guided |\n|---|---|---|---|---|\n";
    for (const auto& diff : diffs) {
      for (float t : d.thresholds) {
        auto red = [&](const char* a, const char* ref) {
          const Row* x = find_row(rows, diff, a, t);
          const Row* y = find_row(rows, diff, ref, t);
          if (!x || !y) return std::string("-");
          return pct(reduction(x->stats.cd_mean(), y->stats.cd_mean())) + " (M " + fmt(x->stats.motions_mean(), 1) +
                 " vs " + fmt(y->stats.motions_mean(), 1) + ")";
        };
        o << "| " << diff << " | " << thr(t) << " | " << red("guided-memory", "guided") << " | "
          << red("exposure-memory", "exposure") << " | " << red("memory-guided", "guided") << " |\n";
      }
    }
    o << '\n';
  }
  // Equal motions: CD after exactly k pushes (total budget k, lowest threshold; prefix rule).
  o << "### Equal motions: CD (mm) / better rate after a total budget of k pushes (lowest threshold "
    << thr(d.thresholds.front()) << "; M = mean motions actually made)\n\n";
  for (const auto& diff : diffs) {
    o << "**" << diff << "**\n\n| k |";
    std::vector<std::string> pm;
    for (const auto& m : methods)
      if (m != "baseline") pm.push_back(m);
    for (const auto& m : pm) o << ' ' << method_label(m) << " |";
    o << "\n|---|";
    for (std::size_t i = 0; i < pm.size(); ++i) o << "---|";
    o << '\n';
    for (int k = 0; k <= total; ++k) {
      o << "| " << k << " |";
      for (const auto& m : pm) {
        const CurvePoint* p = nullptr;
        for (const auto& c : curve)
          if (c.difficulty == diff && c.method == m && c.budget == k) p = &c;
        if (!p) {
          o << " - |";
          continue;
        }
        o << ' ' << fmt(1e3 * p->stats.cd_mean(), 2) << " / " << pct(p->stats.better_rate(), 0) << " (M "
          << fmt(p->stats.motions_mean(), 1) << ") |";
      }
      o << '\n';
    }
    o << '\n';
  }
  // Equal motions, paired: the claim at the same push budget, scene by scene.
  o << "### Equal motions, paired: CD (mm) of A minus B after a total budget of k pushes (lowest threshold "
    << thr(d.thresholds.front()) << "), 95 % bootstrap interval over scenes "
       "(scenes that have both episodes; with memory only the scenes it ran on)\n\n";
  {
    const bool memory = std::find(methods.begin(), methods.end(), "guided-memory") != methods.end();
    o << "| Scenes | k | guided - random | guided - random-region | exposure - guided |"
      << (memory ? " guided+memory - guided | guided+memory - random |\n|---|---|---|---|---|---|---|\n"
                 : "\n|---|---|---|---|---|\n");
    auto cell = [&](const std::string& c, const char* a, const char* b, int k) {
      return paired_cell(d, methods, c, a, b, d.thresholds.front(), k);
    };
    std::vector<int> ks;
    for (int k = 2; k < total; k += 2) ks.push_back(k);
    if (total > 0) ks.push_back(total);
    for (const auto& c : paired_columns(diffs))
      for (int k : ks) {
        o << "| " << c << " | " << k << " | " << cell(c, "guided", "random", k) << " | "
          << cell(c, "guided", "random-region", k) << " | " << cell(c, "exposure", "guided", k) << " |";
        if (memory)
          o << " " << cell(c, "guided-memory", "guided", k) << " | " << cell(c, "guided-memory", "random", k) << " |";
        o << "\n";
      }
  }
  o << '\n';
  // Cost of the episodes (CPU time of their threads: robust on a shared machine).
  o << "### Cost of the episodes\n\n| Difficulty | Method | Episodes | Scene CPU (s) | Episode CPU (s) | of which "
       "physics | Pushes | Estimates computed | reused |\n|---|---|---|---|---|---|---|---|---|\n";
  double cpu_all = 0.0, wall_all = 0.0;
  for (const auto& diff : diffs) {
    std::map<std::string, std::array<double, 7>> acc;
    for (const auto& [scene, eps] : d.episodes.at(diff)) {
      for (const auto& [name, f] : eps) {
        auto& a = acc[name];
        a[0] += 1;
        a[1] += f.scene_cpu_seconds;
        a[2] += f.record.cpu_seconds;
        a[3] += f.record.physics_seconds;
        a[4] += static_cast<double>(f.record.steps.size() - 1);
        a[5] += static_cast<double>(f.estimated);
        a[6] += static_cast<double>(f.reused);
        cpu_all += f.scene_cpu_seconds + f.record.cpu_seconds;
        wall_all += f.record.wall_seconds + f.scene_seconds;
      }
    }
    for (const auto& [name, a] : acc)
      o << "| " << diff << " | " << name << " | " << a[0] << " | " << fmt(a[1] / a[0], 1) << " | "
        << fmt(a[2] / a[0], 1) << " | " << fmt(a[3] / a[0], 1) << " | " << fmt(a[4] / a[0], 1) << " | "
        << fmt(a[5] / a[0], 0) << " | " << fmt(a[6] / a[0], 0) << " |\n";
  }
  o << "\nAll episodes: " << fmt(cpu_all, 0) << " CPU seconds (" << fmt(cpu_all / 120.0, 1)
    << " min on 2 fully available cores), " << fmt(wall_all, 0) << " s summed episode wall time.\n\n";
  return o.str();
}

// ---- gnuplot figures ----

/// Writes the data files and scripts under <out>/plots and runs gnuplot (pngcairo). Returns the
/// PNG paths written; a missing gnuplot is reported, not fatal.
inline std::vector<std::string> write_plots(const std::string& out, const SweepData& d, const std::vector<Row>& rows,
                                            const std::vector<std::string>& methods,
                                            const std::vector<CurvePoint>& curve, int total,
                                            std::vector<std::string>& warnings) {
  const fs::path dir = fs::path(out) / "plots";
  fs::create_directories(dir);
  const std::vector<std::string> diffs = difficulties_in(d);
  const float tp = d.thresholds.front();  // the figures' threshold (the lowest: most pushes)
  std::vector<std::string> pngs;
  auto quoted = [](const std::string& s) { return "\"" + s + "\""; };

  // Fig. 7: CD and better rate by difficulty, one bar per method.
  {
    std::ostringstream dat;
    dat << "difficulty";
    for (const auto& m : methods) dat << ' ' << quoted(method_label(m));
    for (const auto& m : methods) dat << ' ' << quoted(method_label(m) + " BR");
    dat << '\n';
    for (const auto& diff : diffs) {
      dat << diff;
      for (const auto& m : methods) {
        const Row* r = find_row(rows, diff, m, tp);
        dat << ' ' << (r ? fmt(1e3 * r->stats.cd_mean(), 4) : "NaN");
      }
      for (const auto& m : methods) {
        const Row* r = find_row(rows, diff, m, tp);
        dat << ' ' << (r && m != "baseline" ? fmt(100.0 * r->stats.better_rate(), 2) : "NaN");
      }
      dat << '\n';
    }
    clutterest_app::write_text_atomic((dir / "fig7.dat").string(), dat.str());
  }
  // Fig. 9: per challenging scene.
  const bool challenging = d.episodes.count("challenging") > 0;
  if (challenging) {
    std::ostringstream dat;
    dat << "scene";
    for (const auto& m : methods) dat << ' ' << quoted(method_label(m));
    for (const auto& m : methods) dat << ' ' << quoted(method_label(m) + " BR");
    dat << '\n';
    for (const auto& [scene, eps] : d.episodes.at("challenging")) {
      dat << 'S' << scene + 1;
      std::vector<std::string> br;
      for (const auto& m : methods) {
        const EpisodeRecord* rec = record_of(eps, m, tp);
        Stats s;
        if (rec) s.add(scene_outcome(*rec, m, tp, total));
        dat << ' ' << (rec ? fmt(1e3 * s.cd_mean(), 4) : "NaN");
        br.push_back(rec && m != "baseline" ? fmt(100.0 * s.better_rate(), 2) : "NaN");
      }
      for (const auto& b : br) dat << ' ' << b;
      dat << '\n';
    }
    clutterest_app::write_text_atomic((dir / "fig9.dat").string(), dat.str());
  }
  // Trade-off: one block per (difficulty, method) for the budget curve; threshold points.
  {
    std::ostringstream dat, pts;
    for (const auto& diff : diffs) {
      for (const auto& m : methods) {
        if (m == "baseline") continue;
        // Every block holds at least one (missing) row: gnuplot's `index` does not count empty
        // blocks, and a method without a budget curve (threshold-dependent) would shift the rest.
        dat << "# " << diff << ' ' << m << '\n';
        bool any = false;
        for (const auto& p : curve)
          if (p.difficulty == diff && p.method == m) {
            dat << p.stats.motions_mean() << ' ' << 1e3 * p.stats.cd_mean() << ' ' << p.budget << '\n';
            any = true;
          }
        if (!any) dat << "NaN NaN NaN\n";
        dat << "\n\n";
        pts << "# " << diff << ' ' << m << '\n';
        any = false;
        for (float t : d.thresholds) {
          const Row* r = find_row(rows, diff, m, t);
          if (r) {
            pts << r->stats.motions_mean() << ' ' << 1e3 * r->stats.cd_mean() << ' ' << t << '\n';
            any = true;
          }
        }
        if (!any) pts << "NaN NaN NaN\n";
        pts << "\n\n";
      }
    }
    clutterest_app::write_text_atomic((dir / "tradeoff_curve.dat").string(), dat.str());
    clutterest_app::write_text_atomic((dir / "tradeoff_thresholds.dat").string(), pts.str());
  }

  const int nm = static_cast<int>(methods.size());
  std::ostringstream gp;
  gp << "# generated by run_experiment (report.hpp); run from this directory: gnuplot figures.gp\n"
     << "set terminal pngcairo size 1200,560 font 'DejaVu Sans,11'\n"
     << "set style data histograms\nset style histogram clustered gap 1\n"
     << "set style fill solid 0.85 border -1\nset boxwidth 0.9\nset grid ytics\n"
     << "set key outside below center horizontal maxrows 3\nset datafile missing 'NaN'\n";  // below: never on a bar
  gp << "set output 'fig7.png'\nset multiplot layout 1,2 title 'Fig. 7: by difficulty (threshold "
     << thr(tp) << ")'\n";
  gp << "set title 'Chamfer distance (mm, lower is better)'\nset yrange [0:*]\n";
  gp << "plot for [i=2:" << nm + 1 << "] 'fig7.dat' using i:xtic(1) title columnheader(i)\n";
  gp << "set title 'Better rate (%)'\nset yrange [0:100]\n";
  gp << "plot for [i=" << nm + 2 << ":" << 2 * nm + 1 << "] 'fig7.dat' using i:xtic(1) title columnheader(i)\n";
  gp << "unset multiplot\n";
  if (challenging) {
    gp << "set terminal pngcairo size 1200,800 font 'DejaVu Sans,11'\nset output 'fig9.png'\n"
       << "set multiplot layout 2,1 title 'Fig. 9: challenging scenes (threshold " << thr(tp) << ")'\n";
    gp << "set title 'Chamfer distance (mm)'\nset yrange [0:*]\n";
    gp << "plot for [i=2:" << nm + 1 << "] 'fig9.dat' using i:xtic(1) title columnheader(i)\n";
    gp << "set title 'Better rate (%)'\nset yrange [0:100]\n";
    gp << "plot for [i=" << nm + 2 << ":" << 2 * nm + 1 << "] 'fig9.dat' using i:xtic(1) title columnheader(i)\n";
    gp << "unset multiplot\n";
  }
  // Trade-off: one panel per difficulty.
  const int nd = static_cast<int>(diffs.size());
  const int cols = nd > 1 ? 2 : 1, rws = (nd + 1) / 2;
  gp << "set terminal pngcairo size " << 600 * cols << "," << 420 * rws << " font 'DejaVu Sans,10'\n"
     << "set output 'tradeoff.png'\nset style data linespoints\nset yrange [*:*]\nset xrange [0:*]\n"
     << "set key top right\nset multiplot layout " << rws << "," << cols
     << " title 'Accuracy vs efficiency: CD after k pushes (lines, k = 0..budget) and at each threshold (big "
        "points)'\n";
  std::vector<std::string> push_methods;
  for (const auto& m : methods)
    if (m != "baseline") push_methods.push_back(m);
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"};
  for (int di = 0; di < nd; ++di) {
    gp << "set title '" << diffs[static_cast<std::size_t>(di)] << "'\nset xlabel 'mean motions'\nset ylabel 'CD (mm)'\n";
    gp << "plot ";
    for (std::size_t mi = 0; mi < push_methods.size(); ++mi) {
      const int block = di * static_cast<int>(push_methods.size()) + static_cast<int>(mi);
      const char* c = colors[(mi + 1) % 5];
      if (mi) gp << ", ";
      gp << "'tradeoff_curve.dat' index " << block << " using 1:2 with linespoints lw 2 pt 7 ps 0.6 lc rgb '" << c
         << "' title '" << method_label(push_methods[mi]) << "', "
         << "'tradeoff_thresholds.dat' index " << block << " using 1:2 with points pt 5 ps 1.6 lc rgb '" << c
         << "' notitle";
    }
    gp << '\n';
  }
  gp << "unset multiplot\n";
  clutterest_app::write_text_atomic((dir / "figures.gp").string(), gp.str());

  const std::string cmd = "cd '" + dir.string() + "' && gnuplot figures.gp 2> gnuplot.log";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    warnings.push_back("gnuplot failed (exit " + std::to_string(rc) + "), see " + (dir / "gnuplot.log").string());
    return pngs;
  }
  for (const char* f : {"fig7.png", "fig9.png", "tradeoff.png"})
    if (fs::exists(dir / f)) pngs.push_back((dir / f).string());
  return pngs;
}

/// Everything the merge step writes into `out`.
struct Report {
  std::vector<Row> rows;
  std::vector<std::string> pngs, warnings;
  std::string markdown;
};

inline Report write_report(const std::string& out, const SweepData& d, const std::vector<std::string>& wanted,
                           bool plots = true) {
  Report rep;
  const int total = d.config.at("run").at("total").get<int>();
  const std::vector<std::string> methods = methods_in(d, wanted);
  rep.rows = aggregate(d, methods, total);
  const std::vector<CurvePoint> curve = tradeoff(d, methods, total);
  rep.warnings = d.warnings;
  fs::create_directories(out);
  clutterest_app::write_text_atomic((fs::path(out) / "results.json").string(), rows_json(d, rep.rows, total).dump(2) + "\n");
  clutterest_app::write_text_atomic((fs::path(out) / "uncertainty.json").string(), uncertainty_json(d).dump(2) + "\n");
  clutterest_app::write_text_atomic((fs::path(out) / "scenes.csv").string(), scenes_csv(d, methods, total));
  clutterest_app::write_text_atomic((fs::path(out) / "objects.csv").string(), objects_csv(d, methods, total));
  clutterest_app::write_text_atomic((fs::path(out) / "tradeoff.csv").string(), tradeoff_csv(curve));
  rep.markdown = tables_markdown(d, rep.rows, methods, total, curve);
  clutterest_app::write_text_atomic((fs::path(out) / "tables.md").string(), rep.markdown);
  if (plots) rep.pngs = write_plots(out, d, rep.rows, methods, curve, total, rep.warnings);
  return rep;
}

}  // namespace clutterest_experiment
