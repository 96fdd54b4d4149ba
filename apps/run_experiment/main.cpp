// run_experiment: the paper's evaluation (Sec. IV, Tables I-II, Fig. 7 and 9) in the Bullet world.
// Random clutter at easy / normal / hard (10 / 15 / 20 objects) and challenging scenes (20 objects
// over a narrow drop region); Baseline (no push), RandomPush, UncertaintyGuidedPush and
// ExposurePush, each at every stop-rule threshold, on the same scenes and seeds.
//
//   run_experiment [--scenes 20] [--difficulty easy,normal,hard,challenging]
//                  [--methods baseline,random,guided,exposure[,random-memory,guided-memory,...]] [--thresholds 0.15,0.2,0.25]
//                  [--seed 1] [--threads 2] [--objects DIR] [--out DIR]
//                  [--estimator learned|paper|prism] [--model FILE] [--shard i/n]
//                  [--sensor exact|realistic] [--segmentation given|auto|remembering] [--depth-filter PX] [--depth-completion]
//   run_experiment merge --out DIR [--from DIR ...]
//
// Every finished episode is written at once (atomically) under DIR/episodes/ and a rerun skips
// it. An unsharded run ends with the report (results.json, scenes.csv, objects.csv,
// tradeoff.csv, tables.md, plots/*.png); sharded runs (--shard i/n, e.g. a Slurm array or GNU
// parallel, all with the same options) are joined by `merge`.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "clutterest_app/cli.hpp"
#include "clutterest_app/atomic_file.hpp"
#include "clutterest_app/default_model.hpp"
#include "clutterest_app/estimators.hpp"
#include "clutterest_experiment/confirm.hpp"
#include "clutterest_app/policies.hpp"
#include "clutterest_app/policy_flags.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest_experiment/report.hpp"
#include "clutterest_experiment/sweep.hpp"
#include "clutterest_experiment/sweep_data.hpp"

using namespace clutterest_experiment;

namespace {

void parse_shard(const std::string& s, SweepSettings& st) {
  const auto slash = s.find('/');
  CLUTTEREST_CHECK(slash != std::string::npos, "--shard must be i/n (e.g. 0/4), got '" + s + "'");
  try {
    st.shard_index = std::stoi(s.substr(0, slash));
    st.shard_count = std::stoi(s.substr(slash + 1));
  } catch (const std::exception&) {
    throw clutterest::Error("--shard must be i/n with integers, got '" + s + "'");
  }
}

std::vector<float> parse_thresholds(const std::string& s) {
  std::vector<float> t;
  for (const auto& p : split_list(s)) {
    try {
      t.push_back(std::stof(p));
    } catch (const std::exception&) {
      throw clutterest::Error("--thresholds: '" + p + "' is not a number");
    }
  }
  return t;
}

void print_report(const Report& rep, const std::string& out) {
  for (const auto& w : rep.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  std::printf("%s", rep.markdown.c_str());
  std::printf("wrote %s/results.json, scenes.csv, objects.csv, tradeoff.csv, tables.md", out.c_str());
  for (const auto& p : rep.pngs) std::printf(", %s", p.c_str());
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  return clutterest_app::run_main(argc, argv, [](int argc, char** argv) {
    CLI::App app{"Reproduce the paper's Tables I-II and Fig. 7/9 in the Bullet world"};
    SweepSettings s;
    std::string difficulty = "easy,normal,hard,challenging", methods = "baseline,random,guided,exposure";
    std::string thresholds = "0.15,0.2,0.25", shard;
    bool no_progress = false, no_plots = false;
    app.add_option("--scenes", s.scenes, "scenes per difficulty")->capture_default_str();
    app.add_option("--difficulty", difficulty, "comma-separated, any of " + difficulty_list())->capture_default_str();
    app.add_option("--methods", methods,
                   "comma-separated, any of " + method_list() +
                       " (X-memory: strategy X with memory across pushes, docs/memory.md)")
        ->capture_default_str();
    app.add_option("--thresholds", thresholds, "stop-rule uncertainty thresholds")->capture_default_str();
    app.add_option("--seed", s.seed, "sweep seed (scene seeds derive from it)")->capture_default_str();
    app.add_option("--threads", s.threads, "episodes in parallel (0 = all cores)")->capture_default_str();
    app.add_option("--objects", s.objects_dir, "directory of .obj objects instead of the YCB catalogue");
    app.add_option("--out", s.out, "output directory")->capture_default_str();
    CLI::Option* est_opt = app.add_option("--estimator", s.estimator, clutterest_app::estimator_help(false))
                               ->check(CLI::IsMember(clutterest_app::estimator_names(false)))
                               ->capture_default_str();
    app.add_option("--model", s.model,
                   "model file for --estimator learned (default: $CLUTTEREST_MODEL, else "
                   "<prefix>/share/clutterest/models/default.clt, else the source tree's models/default.clt)");
    bool no_hidden = false;
    app.add_flag("--no-hidden-extent", no_hidden, "do not extend shapes under their occluders (docs/uncertainty.md)");
    bool no_freeze = false;
    clutterest_app::add_physics_flag(app, no_freeze);
    bool no_support = false;
    app.add_flag("--no-support", no_support,
                 "completions keep their bottoms at the table, as before 2026-12-22 (sensing/support.hpp)");
    app.add_option("--checker", s.checker, "push feasibility check: heightmap or workspace")
        ->check(CLI::IsMember({"heightmap", "workspace"}))
        ->capture_default_str();
    app.add_option("--sensor", s.sensor,
                   "depth sensor: exact or realistic (docs/sensor.md; without --estimator, realistic runs "
                   "union-calibrated-realistic)")
        ->check(CLI::IsMember({"exact", "realistic"}))
        ->capture_default_str();
    app.add_option("--segmentation", s.segmentation,
                   "masks: given (the renderer's), auto (PclDepthSegmenter from depth alone) or remembering (the "
                   "same, repaired with the previous frame); scored through the segments' matches, "
                   "docs/segmentation.md")
        ->check(CLI::IsMember({"given", "auto", "remembering"}))
        ->capture_default_str();
    clutterest_app::add_depth_flags(app, s.depth_filter, s.depth_completion);
    app.add_option(
           "--fusion", s.fusion,
           "uncertainty fusion: radial-exp (Eq. 7), its lambda presets, linear, max or either (docs/uncertainty.md)")
        ->check(CLI::IsMember(clutterest_app::fusion_flags()))
        ->capture_default_str();
    app.add_option("--shard", shard, "run shard i of n (0-based), e.g. 0/4; join with `merge`");
    app.add_option("--total", s.total, "total push budget per scene")->capture_default_str();
    app.add_option("--per-object", s.per_object, "push budget per object")->capture_default_str();
    app.add_option("--num-objects", s.num_objects, "override the difficulty's object count (0 = keep)");
    app.add_option("--memory-voxel", s.memory_voxel, "accumulation voxel of the -memory methods, metres")
        ->capture_default_str();
    bool no_reuse = false;
    app.add_flag("--no-reuse", no_reuse, "re-estimate objects whose partial cloud did not change");
    app.add_flag("--no-progress", no_progress, "no progress bar");
    app.add_flag("--no-plots", no_plots, "skip gnuplot");
    app.add_flag("--viewer", s.viewer, "also write every episode's viewer.html into <out>/viewer/ (docs/viewer.md)");

    CLI::App* merge = app.add_subcommand("merge", "join the episodes of shard runs and write the report");
    std::vector<std::string> from;
    merge->add_option("--from", from, "sweep output directories to join (default: --out itself)");
    CLI::App* confirm =
        app.add_subcommand("confirm",
                           "run a pre-registered confirmation once (its protocol file, docs/reproduction.md) and write "
                           "confirmation.md / confirmation.json, targets first");
    std::string protocol_path;
    bool report_only = false;
    confirm->add_option("--protocol", protocol_path, "the protocol JSON, committed before the run")
        ->required()
        ->check(CLI::ExistingFile);
    confirm->add_flag("--report-only", report_only, "write the report from the episodes already in --out");
    if (!clutterest_app::parse_args(app, argc, argv)) return 0;

    s.difficulties = split_list(difficulty);
    s.methods = split_list(methods);
    s.thresholds = parse_thresholds(thresholds);
    const bool estimator_given = est_opt->count() > 0;
    if (!estimator_given) s.estimator = clutterest_app::default_estimator_for(s.sensor);
    s.progress = !no_progress;
    s.reuse_estimates = !no_reuse;
    s.hidden_extent = !no_hidden;
    s.support = !no_support;
    s.freeze_at_rest = !no_freeze;
    if (!shard.empty()) parse_shard(shard, s);

    if (merge->parsed()) {
      if (from.empty()) from.push_back(s.out);
      const SweepData d = load_sweep(from, s.out);
      CLUTTEREST_CHECK(!d.episodes.empty(), "merge: no episodes found under " + from.front() + "/episodes");
      const Report rep = write_report(s.out, d, s.methods, !no_plots);
      print_report(rep, s.out);
      return 0;
    }

    if (confirm->parsed()) {
      const Protocol p = read_protocol(protocol_path);
      if (!report_only) {
        SweepSettings base = s;
        base.estimator = p.estimator;
        if (clutterest_app::estimator_needs_model(base.estimator)) {
          const clutterest_app::DataLookup m = clutterest_app::locate_model(base.model, argv[0]);
          CLUTTEREST_CHECK(m.found(), "confirm: " + m.error());
          base.model = m.path.string();
          std::printf("model: %s (%s)\n", base.model.c_str(), m.origin.c_str());
          std::fflush(stdout);
        }
        if (!p.model_digest.empty())
          CLUTTEREST_CHECK(!base.model.empty() && file_digest(base.model) == p.model_digest,
                           "confirm: the model '" + base.model + "' is not the one the protocol was registered with (" +
                               p.model_digest + ")");
        for (const Protocol::Part& part : p.parts) {
          const RunSummary sum = run_sweep(p.sweep(part, base));
          std::fprintf(stderr, "%s: %zu episodes, %zu already done, %zu run in %.1f s\n", part.difficulty.c_str(),
                       sum.items, sum.skipped, sum.ran, sum.wall_seconds);
        }
        if (s.shard_count > 1) {
          std::fprintf(stderr,
                       "shard %d/%d done; when every shard is done: run_experiment --out %s confirm "
                       "--protocol %s --report-only\n",
                       s.shard_index, s.shard_count, s.out.c_str(), protocol_path.c_str());
          return 0;
        }
      }
      const SweepData d = load_sweep({s.out});
      CLUTTEREST_CHECK(!d.episodes.empty(), "confirm: no episodes found under " + s.out + "/episodes");
      const Report rep = write_report(s.out, d, p.methods, !no_plots);
      print_report(rep, s.out);
      const Confirmation c = confirmation_report(d, p);
      clutterest_app::write_text_atomic(s.out + "/confirmation.md", c.markdown);
      clutterest_app::write_text_atomic(s.out + "/confirmation.json", c.report.dump(2) + "\n");
      std::printf("%s\nwrote %s/confirmation.md, confirmation.json\n", c.markdown.c_str(), s.out.c_str());
      return 0;
    }

    if (clutterest_app::estimator_needs_model(s.estimator)) {
      const clutterest_app::DataLookup m = clutterest_app::locate_model(s.model, argv[0]);
      if (m.found()) {
        s.model = m.path.string();
        std::printf("model: %s (%s)\n", s.model.c_str(), m.origin.c_str());
        std::fflush(stdout);
      } else {
        CLUTTEREST_CHECK(!m.named && !estimator_given, m.error());
        std::fprintf(stderr, "warning: %s; using --estimator prism\n", m.error().c_str());
        s.estimator = "prism";
      }
    }
    const RunSummary sum = run_sweep(s);
    std::fprintf(stderr, "%zu episodes in this %s: %zu already done, %zu run in %.1f s\n", sum.items,
                 s.shard_count > 1 ? "shard" : "sweep", sum.skipped, sum.ran, sum.wall_seconds);
    if (s.shard_count > 1) {
      std::fprintf(stderr, "shard %d/%d done; when every shard is done: run_experiment merge --out %s\n", s.shard_index,
                   s.shard_count, s.out.c_str());
      return 0;
    }
    const SweepData d = load_sweep({s.out});
    const Report rep = write_report(s.out, d, s.methods, !no_plots);
    print_report(rep, s.out);
    return 0;
  });
}
