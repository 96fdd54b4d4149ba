#pragma once
// The sweep's names: difficulties, and the methods as one table (strategy x memory).

#include <string>
#include <vector>

namespace clutterest_experiment {

/// Every scene difficulty, in the order that seeds their scenes (ClutterSettings::difficulties()).
const std::vector<std::string>& all_difficulties();
/// "easy, normal, ...": every difficulty, for help texts and errors.
std::string difficulty_list();
/// The dense protocol's difficulties (the default sweep); "sparse" is the spread-out protocol.
const std::vector<std::string>& dense_difficulties();

/// One method of the sweep: a strategy (clutterest_app::make_strategy's flag), with or without
/// memory across pushes (MemoryExplorer, docs/memory.md). Every strategy runs under two names,
/// X and X-memory, except baseline (no pushes) and memory-guided (it needs the memory).
struct Method {
  std::string name;
  std::string label;     ///< display name (the paper's and ours)
  std::string strategy;  ///< none | random | guided | guided-fig4 | exposure | memory-guided
  bool region = false;   ///< RandomPush starting anywhere in the object's region
  bool memory = false;
  std::string twin;  ///< the same strategy with the other memory setting; empty when none
};
const std::vector<Method>& method_table();
/// The row of `name`; throws clutterest::Error naming every method when there is none.
const Method& find_method(const std::string& name);
/// The methods' names in table order.
const std::vector<std::string>& all_methods();
std::string method_label(const std::string& m);
bool uses_memory(const std::string& m);
/// The memory twin of `m` (X <-> X-memory), or "" when it has none.
std::string memory_twin(const std::string& m);
/// "a, b, ..., z": every method, for help texts and errors.
std::string method_list();
/// Index of `d` in all_difficulties(); throws clutterest::Error for an unknown one.
int difficulty_index(const std::string& d);
/// Splits "a,b,c" (empty parts dropped).
std::vector<std::string> split_list(const std::string& s);

}  // namespace clutterest_experiment
