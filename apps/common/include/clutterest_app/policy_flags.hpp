#pragma once
// The policy flags of every loop program (ur5_push_loop, plan_push), defined once: --estimator,
// --model, --strategy, --checker and --fusion, their values and help texts from the choices
// (policies.hpp, estimators.hpp). The depth processing flags are in cli.hpp.

#include <string>

#include <CLI/CLI.hpp>

#include "clutterest_app/cli.hpp"  // add_depth_flags
#include "clutterest_app/estimators.hpp"
#include "clutterest_app/policies.hpp"

namespace clutterest_app {

/// Where the flags' values go (the program's own options).
struct PolicyFlagTargets {
  std::string& estimator;
  std::string& model;
  std::string& strategy;
  std::string& checker;
  std::string& fusion;
};

inline void add_policy_flags(CLI::App& app, const PolicyFlagTargets& t) {
  app.add_option("--estimator", t.estimator, estimator_help())
      ->check(CLI::IsMember(estimator_names()))
      ->capture_default_str();
  app.add_option("--model", t.model,
                 "model file (.clt) with networks 'shape' and 'scale' (default: $CLUTTEREST_MODEL, "
                 "else <prefix>/share/clutterest/models/default.clt, else the source tree's models/default.clt)");
  app.add_option("--strategy", t.strategy, strategy_help())
      ->check(CLI::IsMember(strategy_flags()))
      ->capture_default_str();
  app.add_option("--checker", t.checker, checker_help())->check(CLI::IsMember(checker_flags()))->capture_default_str();
  app.add_option("--fusion", t.fusion, fusion_help())->check(CLI::IsMember(fusion_flags()))->capture_default_str();
}

}  // namespace clutterest_app
