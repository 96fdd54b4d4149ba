#pragma once
// A pre-registered confirmation (docs/reproduction.md, "Pre-registered confirmation"): a protocol file written
// and committed before the run fixes the seed, the scenes per difficulty, the methods, the push
// budgets (stop rule off) and the endpoints; `run_experiment confirm --protocol P` runs it once and
// writes confirmation.md / confirmation.json, whose first lines say which targets were met.
//
// Every comparison is paired on the same scenes at a fixed budget k: the pooled per-object CD of
// A minus B, its percentile-bootstrap interval over scenes, Wilcoxon's signed-rank test on the
// per-scene differences, and Holm's correction over the budgets of the same comparison (the
// interval at the level Holm's step-down tests that budget at).

#include <optional>
#include <string>
#include <vector>

#include "clutterest/eval/rank_statistics.hpp"
#include "clutterest/eval/statistics.hpp"
#include "clutterest_experiment/sweep.hpp"
#include "clutterest_experiment/sweep_data.hpp"

namespace clutterest_experiment {

struct Protocol {
  struct Part {
    std::string difficulty;
    int scenes = 0;
  };
  struct Comparison {
    std::string a, b;                  ///< A - B
    std::vector<std::string> columns;  ///< "pooled" (every part) or a difficulty
  };
  std::string name;
  std::uint64_t seed = 0;
  std::vector<Part> parts;
  std::vector<std::string> methods;
  std::vector<int> budgets;  ///< k: total push budgets, the stop rule off
  int per_object = 2;
  std::string estimator = "learned";
  std::string model_digest;  ///< fnv1a of the model file the protocol was written for
  double alpha = 0.05;
  Comparison primary;  ///< at primary_k, column "pooled"
  int primary_k = 6;
  std::string best;                   ///< our best strategy with memory (target: vs random-memory); "" none
  std::string reference;              ///< its memory twin's baseline, e.g. random-memory
  double best_reduction = 0.25;       ///< target: best >= 25 % lower CD than reference (challenging)
  double hard_reduction = 0.55;       ///< target: best >= 55 % lower than no interaction (hard)
  double hard_motions = 6.3;          ///< ... at <= this many motions
  std::vector<Comparison> secondary;  ///< reported at every k, Holm over k
  /// The dose-response (dose.hpp): target "A - B's slope on occlusion is below zero, its interval too".
  struct Dose {
    std::string a, b;
    int k = 0;
    std::vector<std::string> levels;  ///< parts' difficulties, least to most occluded
  };
  std::optional<Dose> dose;

  /// Throws clutterest::Error naming the first problem.
  void validate() const;
  /// The sweep of one part (threshold 0: the stop rule never ends a run; total = max budget).
  SweepSettings sweep(const Part& part, const SweepSettings& base) const;
};

/// Reads and validates a protocol JSON file (docs/reproduction.md shows one).
Protocol read_protocol(const std::string& path);

/// One paired comparison at one budget.
struct PairedTest {
  std::string a, b, column;
  int k = 0;
  std::size_t scenes = 0;
  clutterest::Interval diff;       ///< pooled CD of A - B (m), 95 % bootstrap interval
  clutterest::Interval holm_diff;  ///< the same at the Holm level of its rank among the budgets
  double holm_level = 0.95;
  double cd_a = 0.0, cd_b = 0.0;  ///< pooled CD (m)
  double motions_a = 0.0, motions_b = 0.0;
  clutterest::SignedRankTest wilcoxon;  ///< on the per-scene differences of the pooled CD
  double p_holm = 0.0;                  ///< Wilcoxon p after Holm over the budgets
  double reduction() const { return cd_b > 0.0 ? (cd_b - cd_a) / cd_b : 0.0; }
};

/// Tests of a - b over `ks` on the scenes of `column` (pooled: every difficulty in the data),
/// with Holm's correction over ks.
std::vector<PairedTest> paired_tests(const SweepData& d, const std::string& column, const std::string& a,
                                     const std::string& b, const std::vector<int>& ks, double alpha);

struct Confirmation {
  std::string markdown;
  json report;
  bool all_met = false;
};

/// The report of a finished confirmation: the targets first, then every test.
Confirmation confirmation_report(const SweepData& d, const Protocol& p);

}  // namespace clutterest_experiment
