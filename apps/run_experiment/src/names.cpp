#include "clutterest_experiment/names.hpp"

#include <algorithm>
#include <sstream>

#include "clutterest/core/error.hpp"
#include "clutterest_app/policies.hpp"
#include "clutterest_bullet/bullet_world.hpp"

namespace clutterest_experiment {

const std::vector<std::string>& all_difficulties() { return clutterest::bullet::ClutterSettings::difficulties(); }
const std::vector<std::string>& dense_difficulties() {
  static const std::vector<std::string> d = {"easy", "normal", "hard", "challenging"};
  return d;
}
const std::vector<Method>& method_table() {
  static const std::vector<Method> t = MethodsOf<clutterest_app::Strategy>::table();
  return t;
}

std::string difficulty_list() {
  std::string out;
  for (const auto& d : all_difficulties()) out += (out.empty() ? "" : ", ") + d;
  return out;
}

std::string method_list() {
  std::string out;
  for (const Method& m : method_table()) out += (out.empty() ? "" : ", ") + m.name;
  return out;
}

const Method& find_method(const std::string& name) {
  for (const Method& m : method_table())
    if (m.name == name) return m;
  throw clutterest::Error("unknown method '" + name + "' (expected one of " + method_list() + ")");
}

const std::vector<std::string>& all_methods() {
  static const std::vector<std::string> m = [] {
    std::vector<std::string> out;
    for (const Method& x : method_table()) out.push_back(x.name);
    return out;
  }();
  return m;
}
std::string method_label(const std::string& m) {
  for (const Method& x : method_table())
    if (x.name == m) return x.label;
  return m;
}
bool uses_memory(const std::string& m) { return find_method(m).memory; }
clutterest::ThresholdDependence method_threshold_rule(const std::string& m) {
  return clutterest_app::make_strategy(find_method(m).strategy).threshold_dependence();
}
std::string memory_twin(const std::string& m) { return find_method(m).twin; }

int difficulty_index(const std::string& d) {
  const auto& all = all_difficulties();
  const auto it = std::find(all.begin(), all.end(), d);
  CLUTTEREST_CHECK(it != all.end(), "unknown difficulty '" + d + "' (expected one of " + difficulty_list() + ")");
  return static_cast<int>(it - all.begin());
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, ',')) {
    part.erase(0, part.find_first_not_of(" \t"));
    part.erase(part.find_last_not_of(" \t") + 1);
    if (!part.empty()) out.push_back(part);
  }
  return out;
}

}  // namespace clutterest_experiment
