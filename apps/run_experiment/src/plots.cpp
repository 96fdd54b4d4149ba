// The report's figures (plots.hpp): the data files are written here, the figures drawn by the
// scripts in apps/run_experiment/plots (installed as <prefix>/share/clutterest/plots).
#include "clutterest_experiment/plots.hpp"

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "clutterest/core/error.hpp"
#include "clutterest_app/atomic_file.hpp"
#include "clutterest_app/default_model.hpp"
#include "clutterest_experiment/names.hpp"
#include "clutterest_experiment/tables.hpp"

namespace clutterest_experiment {

namespace fs = std::filesystem;

namespace {

/// `s` as a gnuplot string literal.
std::string gp_string(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

/// `s` as one word of a POSIX shell command line.
std::string sh_word(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// "array name[n] = [...]": a gnuplot array of strings.
std::string gp_array(const std::string& name, const std::vector<std::string>& v) {
  std::string a = "array " + name + "[" + std::to_string(v.size()) + "] = [";
  for (std::size_t i = 0; i < v.size(); ++i) a += (i ? ", " : "") + gp_string(v[i]);
  return a + "]";
}

}  // namespace

std::string plot_scripts_dir() {
  const clutterest_app::DataLookup found = clutterest_app::locate_data(clutterest_app::plot_scripts_query());
  CLUTTEREST_CHECK(found.found(), found.error() + "; run with --no-plots to skip the figures");
  const std::string dir = found.path.string();
  for (const char* f : {"style.gp", "fig7.gp", "fig9.gp", "tradeoff.gp"}) {
    std::error_code ec;
    CLUTTEREST_CHECK(fs::is_regular_file(fs::path(dir) / f, ec),
                     "the gnuplot script '" + (fs::path(dir) / f).string() +
                         "' is missing (the figures' scripts are read from <prefix>/share/clutterest/plots or the "
                         "source tree's apps/run_experiment/plots); run with --no-plots to skip the figures");
  }
  return dir;
}

std::vector<std::string> write_plots(const std::string& out, const SweepData& d, const std::vector<Row>& rows,
                                     const std::vector<std::string>& methods, const std::vector<CurvePoint>& curve,
                                     int total, std::vector<std::string>& warnings) {
  const std::string scripts = plot_scripts_dir();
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

  // The commands, kept next to the data so that the figures can be redrawn by hand.
  std::ostringstream sh;
  sh << "#!/bin/sh\n# written by run_experiment (plots.cpp); run from this directory: sh gnuplot.sh\nset -e\n";
  auto gnuplot = [&](const std::string& vars, const char* script) {
    sh << "gnuplot -e " << sh_word("scripts=" + gp_string(scripts) + "; " + vars) << ' '
       << sh_word((fs::path(scripts) / script).string()) << '\n';
  };
  const std::string figure = "nm=" + std::to_string(methods.size()) + "; thr=" + gp_string(thr(tp));
  auto files = [](const char* data, const char* output) {
    return std::string("data=") + gp_string(data) + "; output=" + gp_string(output) + "; ";
  };
  gnuplot(files("fig7.dat", "fig7.png") + figure, "fig7.gp");
  if (challenging) gnuplot(files("fig9.dat", "fig9.png") + figure, "fig9.gp");
  std::vector<std::string> labels;
  for (const auto& m : methods)
    if (m != "baseline") labels.push_back(method_label(m));
  if (!labels.empty() && !diffs.empty())
    gnuplot("curve=\"tradeoff_curve.dat\"; points=\"tradeoff_thresholds.dat\"; output=\"tradeoff.png\"; " +
                gp_array("diffs", diffs) + "; " + gp_array("labels", labels),
            "tradeoff.gp");
  clutterest_app::write_text_atomic((dir / "gnuplot.sh").string(), sh.str());

  const std::string cmd = "cd " + sh_word(dir.string()) + " && sh gnuplot.sh 2> gnuplot.log";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    warnings.push_back("gnuplot failed (exit " + std::to_string(rc) + "), see " + (dir / "gnuplot.log").string());
    return pngs;
  }
  for (const char* f : {"fig7.png", "fig9.png", "tradeoff.png"})
    if (fs::exists(dir / f)) pngs.push_back((dir / f).string());
  return pngs;
}

}  // namespace clutterest_experiment
