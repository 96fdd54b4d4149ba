// Reading a sweep's episodes back and looking them up (sweep_data.hpp).
#include "clutterest_experiment/sweep_data.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "clutterest/core/error.hpp"
#include "clutterest_app/atomic_file.hpp"
#include "clutterest_experiment/names.hpp"
#include "clutterest_experiment/prefix_rule.hpp"

namespace clutterest_experiment {

namespace fs = std::filesystem;

std::string record_name(const EpisodeFile& f) {
  if (f.record.rule != ThresholdRule::dependent) return f.record.method;
  char t[32];
  std::snprintf(t, sizeof t, "_t%.4f", static_cast<double>(f.record.threshold));
  return f.record.method + t;
}

SweepData load_sweep(const std::vector<std::string>& dirs, const std::string& into) {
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
    CLUTTEREST_CHECK(key == d.key,
                     "'" + dir + "' was run with another configuration (key " + key + ", expected " + d.key + ")");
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
      CLUTTEREST_CHECK(f.key == d.key,
                       "episode '" + p.string() + "' has run key " + f.key + ", the sweep's is " + d.key);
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
          d.warnings.push_back(diff + " scene " + std::to_string(scene) + ": step 0 of '" + name + "' differs from '" +
                               ref->record.method + "' (non-deterministic world?)");
      }
    }
  }
  return d;
}

const EpisodeRecord* baseline_of(const std::map<std::string, EpisodeFile>& methods) {
  const auto it = methods.find("baseline");
  if (it != methods.end()) return &it->second.record;
  for (const auto& [name, f] : methods)  // step 0 of a memoryless method is the baseline
    if (!uses_memory(f.record.method)) return &f.record;
  return nullptr;
}

const EpisodeRecord* record_of(const std::map<std::string, EpisodeFile>& methods, const std::string& method,
                               float threshold) {
  if (method == "baseline") return baseline_of(methods);
  const auto it = methods.find(method);
  if (it != methods.end()) return &it->second.record;
  for (const auto& [name, f] : methods)
    if (f.record.method == method && f.record.threshold == threshold) return &f.record;
  return nullptr;
}

Outcome scene_outcome(const EpisodeRecord& rec, const std::string& method, float threshold, int total) {
  if (method == "baseline") {
    Outcome o = outcome_at(rec, rec.threshold, 0);
    return o;
  }
  return outcome_at(rec, threshold, std::min(total, rec.total));
}

std::vector<std::string> methods_in(const SweepData& d, const std::vector<std::string>& wanted) {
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

std::vector<std::string> difficulties_in(const SweepData& d) {
  std::vector<std::string> out;
  for (const auto& x : all_difficulties())
    if (d.episodes.count(x)) out.push_back(x);
  return out;
}

std::vector<std::string> pooled_of(const std::string& column) {
  if (column == "pooled") return {"easy", "normal", "hard"};
  return {column};
}

}  // namespace clutterest_experiment
