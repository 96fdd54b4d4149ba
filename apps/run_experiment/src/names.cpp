#include "clutterest_experiment/names.hpp"

#include <algorithm>
#include <sstream>

#include "clutterest/core/error.hpp"
#include "clutterest_bullet/bullet_world.hpp"

namespace clutterest_experiment {

const std::vector<std::string>& all_difficulties() { return clutterest::bullet::ClutterSettings::difficulties(); }
const std::vector<std::string>& dense_difficulties() {
  static const std::vector<std::string> d = {"easy", "normal", "hard", "challenging"};
  return d;
}
const std::vector<Method>& method_table() {
  // {name, label, strategy, region, memory, twin}
  static const std::vector<Method> t = {
      {"baseline", "Baseline (no push)", "none", false, false, ""},
      {"random", "RandomPush", "random", false, false, "random-memory"},
      {"guided", "UncertaintyGuidedPush", "guided", false, false, "guided-memory"},
      {"exposure", "ExposurePush (new)", "exposure", false, false, "exposure-memory"},
      {"guided-memory", "UncertaintyGuidedPush + memory", "guided", false, true, "guided"},
      {"exposure-memory", "ExposurePush + memory", "exposure", false, true, "exposure"},
      {"memory-guided", "MemoryGuidedPush + memory", "memory-guided", false, true, ""},
      {"guided-fig4", "UncertaintyGuidedPush, Fig. 4 reading", "guided-fig4", false, false, "guided-fig4-memory"},
      {"random-region", "RandomPush, start anywhere in the heap", "random", true, false, "random-region-memory"},
      {"random-memory", "RandomPush + memory", "random", false, true, "random"},
      {"guided-fig4-memory", "UncertaintyGuidedPush, Fig. 4 reading + memory", "guided-fig4", false, true,
       "guided-fig4"},
      {"random-region-memory", "RandomPush, start anywhere in the heap + memory", "random", true, true,
       "random-region"},
      // The 2 x 2 (x 3 aims) of "Where the advantage comes from": Eq. (8) or a random order of the
      // same targets, crossed with Eq. (9), its Fig. 4 reading or a random aim on the target.
      {"guided-random-aim", "Eq. (8) target, random aim", "guided-random-aim", false, false,
       "guided-random-aim-memory"},
      {"random-target", "random target, Eq. (9) aim", "random-target", false, false, "random-target-memory"},
      {"random-target-fig4", "random target, Fig. 4 aim", "random-target-fig4", false, false,
       "random-target-fig4-memory"},
      {"random-target-random-aim", "random target, random aim (guided's eligibility)", "random-target-random-aim",
       false, false, "random-target-random-aim-memory"},
      {"guided-random-aim-memory", "Eq. (8) target, random aim + memory", "guided-random-aim", false, true,
       "guided-random-aim"},
      {"random-target-memory", "random target, Eq. (9) aim + memory", "random-target", false, true, "random-target"},
      {"random-target-fig4-memory", "random target, Fig. 4 aim + memory", "random-target-fig4", false, true,
       "random-target-fig4"},
      {"random-target-random-aim-memory", "random target, random aim (guided's eligibility) + memory",
       "random-target-random-aim", false, true, "random-target-random-aim"},
      // Ours: the Eq. (8) target, pushed where ExposurePush predicts the most is revealed.
      {"guided-exposure-aim", "Eq. (8) target, exposure aim (ours)", "guided-exposure-aim", false, false,
       "guided-exposure-aim-memory"},
      {"guided-exposure-aim-memory", "Eq. (8) target, exposure aim (ours) + memory", "guided-exposure-aim", false, true,
       "guided-exposure-aim"},
  };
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
