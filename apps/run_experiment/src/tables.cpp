// The markdown tables of a sweep (tables.hpp).
#include "clutterest_experiment/tables.hpp"

#include "clutterest_experiment/advantage.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <sstream>
#include <utility>

#include "clutterest_experiment/names.hpp"

namespace clutterest_experiment {

std::string fmt(double x, int prec) {
  if (!std::isfinite(x)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, x);
  return b;
}
std::string pct(double x, int prec) { return std::isfinite(x) ? fmt(100.0 * x, prec) + " %" : "-"; }

std::string paired_cell(const SweepData& d, const std::vector<std::string>& methods, const std::string& column,
                        const char* a, const char* b, float threshold, int total) {
  if (std::find(methods.begin(), methods.end(), a) == methods.end() ||
      std::find(methods.begin(), methods.end(), b) == methods.end())
    return "-";
  const clutterest::Interval iv = paired_cd(d, column, a, b, threshold, total);
  if (!std::isfinite(iv.mean)) return "-";
  return fmt(1e3 * iv.mean, 2) + " [" + fmt(1e3 * iv.lo, 2) + ", " + fmt(1e3 * iv.hi, 2) + "]";
}
std::string thr(float t) { return fmt(t, 2); }

const Row* find_row(const std::vector<Row>& rows, const std::string& diff, const std::string& m, float t) {
  for (const Row& r : rows)
    if (r.difficulty == diff && r.method == m && r.threshold == t) return &r;
  return nullptr;
}

double reduction(double a, double b) { return b > 0.0 ? (b - a) / b : std::nan(""); }

std::string tables_markdown(const SweepData& d, const std::vector<Row>& rows, const std::vector<std::string>& methods,
                            int total, const std::vector<CurvePoint>& curve) {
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
      o << ' '
        << (b ? fmt(b->stats.visibility().mean, 2) + " / " + pct(b->stats.visibility().share_below, 0)
              : std::string("-"))
        << " | - | - | - | - | - |";
    }
    o << "\n\n";
  };
  if (!random_diffs.empty()) {
    std::vector<std::string> cols;
    if (std::find(random_diffs.begin(), random_diffs.end(), "sparse") == random_diffs.end() || random_diffs.size() > 1)
      cols.push_back("pooled");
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
        if (r && m != "baseline")
          o << " / " << pct(r->stats.better_rate(), 0) << " / " << fmt(r->stats.motions_mean(), 1);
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
      o << "| " << diff << " | " << thr(t) << " | " << red(g, b) << " | " << red(r, b) << " | " << red(e, b) << " | "
        << red(g, r) << " | " << red(e, g) << " |\n";
    }
  }
  o << '\n';
  // Paired differences on the same scenes (what the claim rests on): a negative value with an
  // interval below zero means the first method leaves less error than the second.
  o << "### Paired differences on the same scenes: CD (mm) of A minus B, 95 % bootstrap interval over scenes\n\n"
       "| Scenes | Threshold | guided - baseline | guided - random | guided-fig4 - random | exposure - random | random "
       "- baseline |\n"
       "|---|---|---|---|---|---|---|\n";
  {
    auto cell = [&](const std::string& c, const char* a, const char* b, float t) {
      return paired_cell(d, methods, c, a, b, t, total);
    };
    for (const auto& c : paired_columns(diffs))
      for (float t : d.thresholds)
        o << "| " << c << " | " << thr(t) << " | " << cell(c, "guided", "baseline", t) << " | "
          << cell(c, "guided", "random", t) << " | " << cell(c, "guided-fig4", "random", t) << " | "
          << cell(c, "exposure", "random", t) << " | " << cell(c, "random", "baseline", t) << " |\n";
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
      o << "| " << c << " | " << u.objects << " | " << u.occluded << " | " << u.visible << " | "
        << fmt(u.spearman_cd, 2) << " | " << fmt(u.auroc_occluded, 2) << " | " << fmt(u.median_visible, 2) << " | "
        << u.revealed << " | " << pct(u.revealed_fell, 0) << " |\n";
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
      return std::to_string(n[status]) + " (" + pct(total_pushes ? double(n[status]) / total_pushes : std::nan(""), 0) +
             ")";
    };
    o << "| " << m << " | " << total_pushes << " | " << share("executed") << " | " << share("unreachable") << " | "
      << share("collision") << " | " << share("failed") << " | " << share("rejected") << " | " << repeated << " |\n";
  }
  o << '\n';
  // Memory across pushes (docs/memory.md): every method with memory against its memoryless twin
  // (names.hpp), the pairs that ran.
  std::vector<std::pair<std::string, std::string>> twins;
  for (const auto& m : methods) {
    const std::string t = memory_twin(m);
    if (uses_memory(m) && !t.empty() && std::find(methods.begin(), methods.end(), t) != methods.end())
      twins.emplace_back(m, t);
  }
  if (!twins.empty()) {
    o << "### Memory across pushes: CD reduction (and motions) of each method with memory against its twin without\n\n"
         "| Difficulty | Threshold |";
    for (const auto& [m, t] : twins) o << ' ' << m << " vs " << t << " |";
    o << "\n|---|---|";
    for (std::size_t i = 0; i < twins.size(); ++i) o << "---|";
    o << '\n';
    for (const auto& diff : diffs) {
      for (float t : d.thresholds) {
        o << "| " << diff << " | " << thr(t) << " |";
        for (const auto& [m, twin] : twins) {
          const Row* x = find_row(rows, diff, m, t);
          const Row* y = find_row(rows, diff, twin, t);
          if (!x || !y) {
            o << " - |";
            continue;
          }
          o << ' ' << pct(reduction(x->stats.cd_mean(), y->stats.cd_mean())) << " (M "
            << fmt(x->stats.motions_mean(), 1) << " vs " << fmt(y->stats.motions_mean(), 1) << ") |";
        }
        o << '\n';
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
    << thr(d.thresholds.front())
    << "), 95 % bootstrap interval over scenes "
       "(scenes that have both episodes; with memory only the scenes it ran on)\n\n";
  {
    // The memoryless comparisons, then each method with memory minus its twin, then the methods
    // with memory against each other (guided-memory - random-memory: the claim with memory).
    std::vector<std::pair<std::string, std::string>> pairs = {
        {"guided", "random"}, {"guided", "random-region"}, {"exposure", "guided"}};
    for (const auto& tw : twins) pairs.push_back(tw);
    for (const auto& pr : std::vector<std::pair<std::string, std::string>>{{"guided-memory", "random-memory"},
                                                                           {"guided-memory", "random-region-memory"},
                                                                           {"exposure-memory", "guided-memory"}})
      if (std::find(methods.begin(), methods.end(), pr.first) != methods.end() &&
          std::find(methods.begin(), methods.end(), pr.second) != methods.end())
        pairs.push_back(pr);
    o << "| Scenes | k |";
    for (const auto& [a, b] : pairs) o << ' ' << a << " - " << b << " |";
    o << "\n|---|---|";
    for (std::size_t i = 0; i < pairs.size(); ++i) o << "---|";
    o << '\n';
    auto cell = [&](const std::string& c, const std::string& a, const std::string& b, int k) {
      return paired_cell(d, methods, c, a.c_str(), b.c_str(), d.thresholds.front(), k);
    };
    std::vector<int> ks;
    for (int k = 2; k < total; k += 2) ks.push_back(k);
    if (total > 0) ks.push_back(total);
    for (const auto& c : paired_columns(diffs))
      for (int k : ks) {
        o << "| " << c << " | " << k << " |";
        for (const auto& [a, b] : pairs) o << ' ' << cell(c, a, b, k) << " |";
        o << "\n";
      }
  }
  o << '\n';
  o << advantage_markdown(d, methods, total);  // the 2 x 3 of the guided push's controls, when they ran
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

}  // namespace clutterest_experiment
