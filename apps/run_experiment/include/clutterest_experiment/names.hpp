#pragma once
// The sweep's names: difficulties, and the methods as one table (strategy x memory), derived from
// the programs' strategy choice (clutterest_app/policies.hpp).

#include <string>
#include <type_traits>
#include <vector>

#include "clutterest/interaction/choice.hpp"
#include "clutterest/interaction/strategy.hpp"

namespace clutterest_experiment {

/// Every scene difficulty, in the order that seeds their scenes (ClutterSettings::difficulties()).
const std::vector<std::string>& all_difficulties();
/// "easy, normal, ...": every difficulty, for help texts and errors.
std::string difficulty_list();
/// The dense protocol's difficulties (the default sweep); "sparse" is the spread-out protocol.
const std::vector<std::string>& dense_difficulties();

/// One method of the sweep: a strategy (a flag of the strategy choice: a policy or a preset), with
/// or without memory across pushes (MemoryExplorer, docs/memory.md). Every strategy runs under two
/// names, X and X-memory, except the one that never pushes (the paper's "baseline") and those that
/// declare `needs_memory` (memory-guided: X only, with the memory).
struct Method {
  std::string name;
  std::string label;     ///< display name: the strategy's label, "+ memory" with the memory
  std::string strategy;  ///< the strategy choice's flag
  bool memory = false;
  std::string twin;  ///< the same strategy with the other memory setting; empty when none
};

/// A strategy's `needs_memory` declaration (false when it declares none).
template <class T>
constexpr bool strategy_needs_memory() {
  if constexpr (requires { T::needs_memory; })
    return static_cast<bool>(T::needs_memory);
  else
    return false;
}

template <class S>
struct MethodsOf;
/// The methods of a strategy choice, in its entry order, each followed by its memory twin.
template <class... Ts>
struct MethodsOf<clutterest::StrategyChoice<Ts...>> {
  static std::vector<Method> table() {
    constexpr bool never_pushes[] = {std::is_same_v<Ts, clutterest::NoPush>...};
    constexpr bool needs_memory[] = {strategy_needs_memory<Ts>()...};
    std::vector<Method> t;
    for (const clutterest::ChoiceEntry& e : clutterest::StrategyChoice<Ts...>::entries()) {
      if (never_pushes[e.index]) {
        t.push_back({"baseline", e.label, e.name, false, ""});
      } else if (needs_memory[e.index]) {
        t.push_back({e.name, e.label + " + memory", e.name, true, ""});
      } else {
        t.push_back({e.name, e.label, e.name, false, e.name + "-memory"});
        t.push_back({e.name + "-memory", e.label + " + memory", e.name, true, e.name});
      }
    }
    return t;
  }
};
/// MethodsOf<clutterest_app::Strategy>::table(): the sweep's methods.
const std::vector<Method>& method_table();
/// The row of `name`; throws clutterest::Error naming every method when there is none.
const Method& find_method(const std::string& name);
/// The methods' names in table order.
const std::vector<std::string>& all_methods();
std::string method_label(const std::string& m);
bool uses_memory(const std::string& m);
/// How method m's strategy depends on the stop rule's threshold (its declaration; policies.hpp
/// threshold_rule without building the explorer's policies).
clutterest::ThresholdDependence method_threshold_rule(const std::string& m);
/// The memory twin of `m` (X <-> X-memory), or "" when it has none.
std::string memory_twin(const std::string& m);
/// "a, b, ..., z": every method, for help texts and errors.
std::string method_list();
/// Index of `d` in all_difficulties(); throws clutterest::Error for an unknown one.
int difficulty_index(const std::string& d);
/// Splits "a,b,c" (empty parts dropped).
std::vector<std::string> split_list(const std::string& s);

}  // namespace clutterest_experiment
