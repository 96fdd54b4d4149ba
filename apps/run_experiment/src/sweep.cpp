// The sweep's settings, run key and work items (sweep.hpp).
#include "clutterest_experiment/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest_app/estimators.hpp"
#include "clutterest_experiment/names.hpp"

namespace clutterest_experiment {

namespace fs = std::filesystem;

void SweepSettings::validate() const {
  CLUTTEREST_CHECK(!difficulties.empty(), "sweep: no difficulty selected");
  for (const auto& d : difficulties) (void)difficulty_index(d);
  CLUTTEREST_CHECK(!methods.empty(), "sweep: no method selected");
  CLUTTEREST_CHECK(depth_filter >= -1 && depth_filter <= 32, "sweep: depth_filter must be in [-1, 32] px");
  for (const auto& m : methods) (void)find_method(m);
  CLUTTEREST_CHECK(!thresholds.empty(), "sweep: no threshold given");
  for (float t : thresholds)
    CLUTTEREST_CHECK(t >= 0.0f && t <= 1.0f, "threshold " + std::to_string(t) + " is outside [0, 1]");
  CLUTTEREST_CHECK(scenes >= 1, "sweep: --scenes must be >= 1");
  CLUTTEREST_CHECK(threads >= 0, "sweep: --threads must be >= 0");
  CLUTTEREST_CHECK(shard_count >= 1 && shard_index >= 0 && shard_index < shard_count,
                   "sweep: shard must be i/n with 0 <= i < n");
  CLUTTEREST_CHECK(per_object >= 0 && total >= 0, "sweep: push budgets must be >= 0");
  CLUTTEREST_CHECK(truth_points >= 1, "sweep: truth_points must be >= 1");
  CLUTTEREST_CHECK(memory_voxel > 0.0f && std::isfinite(memory_voxel),
                   "sweep: --memory-voxel must be a positive number of metres");
  CLUTTEREST_CHECK(sensor == "exact" || sensor == "realistic",
                   "unknown sensor '" + sensor + "' (expected exact or realistic)");
  CLUTTEREST_CHECK(segmentation == "given" || segmentation == "auto" || segmentation == "remembering",
                   "unknown segmentation '" + segmentation + "' (expected given, auto or remembering)");
  CLUTTEREST_CHECK(checker == "heightmap" || checker == "workspace",
                   "unknown checker '" + checker + "' (expected heightmap or workspace)");
  const std::vector<std::string> names = clutterest_app::estimator_names(false);
  if (std::find(names.begin(), names.end(), estimator) == names.end()) {
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    throw clutterest::Error("unknown estimator '" + estimator + "' (expected one of " + list + ")");
  }
}

std::vector<float> SweepSettings::sorted_thresholds() const {
  std::vector<float> t = thresholds;
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

std::string fnv1a_hex(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string file_digest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  CLUTTEREST_CHECK(in.good(), "cannot read '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return fnv1a_hex(ss.str());
}

json run_config(const SweepSettings& s) {
  json j;
  j["estimator"] = s.estimator;
  j["model_digest"] = s.estimator != "prism" && !s.model.empty() ? file_digest(s.model) : "";
  j["checker"] = s.checker;
  j["per_object"] = s.per_object;
  j["total"] = s.total;
  j["seed"] = s.seed;
  j["num_objects"] = s.num_objects;
  j["truth_points"] = s.truth_points;
  j["reuse_estimates"] = s.reuse_estimates;
  j["dead_radius"] = s.dead_radius;
  j["arm_reach"] = true;  // the UR5's IK over the push before it is chosen (Ur5ReachCheck)
  j["isolated"] = s.isolated;
  j["memory_voxel"] = s.memory_voxel;
  j["random_candidates"] = 64;
  j["hidden_extent"] = s.hidden_extent;
  if (s.fusion != "radial-exp") j["fusion"] = s.fusion;               // absent: Eq. (7), as in sweeps before the flag
  if (s.sensor != "exact") j["sensor"] = s.sensor;                    // absent: exact depth
  if (s.segmentation != "given") j["segmentation"] = s.segmentation;  // absent: the renderer's masks
  const clutterest::DepthProcessing dp = depth_processing(s);
  if (!dp.empty())  // absent: the frames as the sensor gave them (realistic sweeps before 2026-12-23 too)
    j["depth_processing"] = {{"filter", dp.filter ? dp.filter->radius : 0}, {"completion", dp.completion.has_value()}};
  if (s.support) j["support"] = true;
  if (s.freeze_at_rest)
    j["physics"] =
        "freeze";  // absent: Bullet's islands alone, as in sweeps before 2026-12-24  // absent: bottoms at the table, as in sweeps before 2026-12-22
  std::vector<std::string> objs;
  if (!s.objects_dir.empty()) {
    for (const auto& e : fs::directory_iterator(s.objects_dir)) objs.push_back(e.path().filename().string());
    std::sort(objs.begin(), objs.end());
  }
  j["objects"] = objs;
  j["format"] = 1;
  return j;
}

std::string WorkItem::path(const std::string& out) const {
  char dir[64];
  std::snprintf(dir, sizeof dir, "scene_%03d", scene);
  std::string name = method;
  if (per_threshold) {
    char t[32];
    std::snprintf(t, sizeof t, "_t%.4f", static_cast<double>(threshold));
    name += t;
  }
  return (fs::path(out) / "episodes" / difficulty / dir / (name + ".json")).string();
}

std::uint64_t scene_seed(std::uint64_t seed, const std::string& difficulty, int scene) {
  return clutterest::derive_seed(
      clutterest::derive_seed(seed, static_cast<std::uint64_t>(difficulty_index(difficulty))),
      static_cast<std::uint64_t>(scene));
}

std::vector<WorkItem> work_items(const SweepSettings& s) {
  const std::vector<float> th = s.sorted_thresholds();
  std::vector<std::string> push_methods;
  for (const auto& m : s.methods)
    if (m != "baseline") push_methods.push_back(m);
  const bool baseline = std::find(s.methods.begin(), s.methods.end(), "baseline") != s.methods.end();
  std::vector<WorkItem> items;
  for (const auto& d : all_difficulties()) {
    if (std::find(s.difficulties.begin(), s.difficulties.end(), d) == s.difficulties.end()) continue;
    for (int sc = 0; sc < s.scenes; ++sc) {
      // Baseline needs an episode of its own only when no push method runs on the scene.
      // The scene's first item also reruns its step 0 with the push withheld.
      const std::size_t first = items.size();
      if (baseline && push_methods.empty()) items.push_back({d, sc, "baseline", th.front(), false});
      for (const auto& m : push_methods) {
        if (method_threshold_rule(m) == clutterest::ThresholdDependence::dependent) {
          for (float t : th) items.push_back({d, sc, m, t, true});
        } else {
          items.push_back({d, sc, m, th.front(), false});
        }
      }
      if (items.size() > first) items[first].rerun = true;
    }
  }
  return items;
}

}  // namespace clutterest_experiment
