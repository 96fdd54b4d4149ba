// Episode files: JSON out and back (episode_file.hpp).
#include "clutterest_experiment/episode_file.hpp"

#include <cmath>
#include <filesystem>

#include "clutterest/core/error.hpp"

namespace clutterest_experiment {

namespace fs = std::filesystem;

double number_from(const json& j) { return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>(); }

json to_json(const EpisodeFile& f) {
  const EpisodeRecord& r = f.record;
  json j;
  j["key"] = f.key;
  j["difficulty"] = f.difficulty;
  j["scene"] = f.scene;
  j["scene_seed"] = f.scene_seed;
  j["scene_settled"] = f.scene_settled;
  j["scene_off_table"] = f.scene_off_table;
  j["scene_seconds"] = f.scene_seconds;
  j["rerun_better_rate"] = number_or_null(f.rerun_better_rate);
  j["rerun_max_cd_change"] = number_or_null(f.rerun_max_cd_change);
  j["method"] = r.method;
  j["threshold"] = r.threshold;
  j["total"] = r.total;
  j["rule"] = to_string(r.rule);
  j["wall_seconds"] = r.wall_seconds;
  j["cpu_seconds"] = r.cpu_seconds;
  j["scene_cpu_seconds"] = f.scene_cpu_seconds;
  j["estimated"] = f.estimated;
  j["reused"] = f.reused;
  j["physics_seconds"] = r.physics_seconds;
  j["render_seconds"] = r.render_seconds;
  json objs = json::array();
  for (int k = 0; k < r.num_objects(); ++k) {
    objs.push_back(
        {{"name", r.names[static_cast<std::size_t>(k)]},
         {"category", r.categories[static_cast<std::size_t>(k)]},
         {"evaluated", r.evaluated[static_cast<std::size_t>(k)] != 0},
         {"visible_at_start", !r.visible_at_start.empty() && r.visible_at_start[static_cast<std::size_t>(k)] != 0},
         {"floor_cd", number_or_null(r.floor_cd.empty() ? std::nan("") : r.floor_cd[static_cast<std::size_t>(k)])},
         {"floor_cd_sq",
          number_or_null(r.floor_cd_sq.empty() ? std::nan("") : r.floor_cd_sq[static_cast<std::size_t>(k)])}});
  }
  j["objects"] = objs;
  json iso = json::array(), iso_sq = json::array();
  for (double x : r.isolated_cd) iso.push_back(number_or_null(x));
  for (double x : r.isolated_cd_sq) iso_sq.push_back(number_or_null(x));
  j["isolated_cd"] = iso;
  j["isolated_cd_sq"] = iso_sq;
  json steps = json::array();
  for (const StepRecord& s : r.steps) {
    json js;
    js["means"] = s.means;
    js["pushable"] = s.pushable;
    js["accepted"] = s.accepted;
    js["candidates"] = s.candidates;
    js["stop"] = s.stop;
    js["push"] = s.push ? clutterest_app::to_json(*s.push) : json(nullptr);
    js["status"] = s.status;
    js["pushed_off"] = s.pushed_off;
    js["fallbacks"] = s.fallbacks;
    if (s.push) {
      js["target"] = s.target;
      js["shift"] = s.shift;
      js["moved"] = s.moved;
      js["mean_ties"] = s.mean_ties;
      js["max_ties"] = s.max_ties;
      js["min_ties"] = s.min_ties;
    }
    js["scene_cd"] = number_or_null(s.scene_cd);
    js["scene_cd_sq"] = number_or_null(s.scene_cd_sq);
    if (s.segments >= 0)
      js["segmentation"] = {{"segments", s.segments},
                            {"unmatched", s.unmatched},
                            {"over_segmented", s.over_segmented},
                            {"under_segmented", s.under_segmented}};
    json cd = json::array(), cd_sq = json::array(), vis = json::array(), off = json::array(), state = json::array(),
         vf = json::array(), u = json::array();
    for (const ObjectStep& o : s.objects) {
      cd.push_back(number_or_null(o.cd));
      cd_sq.push_back(number_or_null(o.cd_sq));
      vis.push_back(o.visible ? 1 : 0);
      off.push_back(o.off_table ? 1 : 0);
      state.push_back(clutterest::to_string(o.state));
      vf.push_back(number_or_null(o.visible_fraction));
      u.push_back(number_or_null(o.uncertainty));
    }
    js["cd"] = cd;
    js["cd_sq"] = cd_sq;
    js["visible"] = vis;
    js["off_table"] = off;
    js["state"] = state;
    js["visible_fraction"] = vf;
    js["uncertainty"] = u;
    steps.push_back(js);
  }
  j["steps"] = steps;
  return j;
}

namespace {

clutterest::ScoreState score_state_from_string(const std::string& s, const std::string& where) {
  for (auto st :
       {clutterest::ScoreState::estimated, clutterest::ScoreState::missing, clutterest::ScoreState::off_table}) {
    if (s == clutterest::to_string(st)) return st;
  }
  throw clutterest::Error(where + ": unknown object state '" + s + "'");
}

}  // namespace

ThresholdRule rule_from_string(const std::string& s) {
  if (s == "independent") return ThresholdRule::independent;
  if (s == "sorted_prefix") return ThresholdRule::sorted_prefix;
  if (s == "dependent") return ThresholdRule::dependent;
  throw clutterest::Error("unknown threshold rule '" + s + "'");
}

EpisodeFile episode_from_json(const json& j, const std::string& where) {
  try {
    EpisodeFile f;
    f.key = j.at("key").get<std::string>();
    f.difficulty = j.at("difficulty").get<std::string>();
    f.scene = j.at("scene").get<int>();
    f.scene_seed = j.at("scene_seed").get<std::uint64_t>();
    f.scene_settled = j.at("scene_settled").get<bool>();
    f.scene_off_table = j.at("scene_off_table").get<int>();
    f.scene_seconds = j.at("scene_seconds").get<double>();
    f.rerun_better_rate = number_from(j.at("rerun_better_rate"));
    f.rerun_max_cd_change = number_from(j.at("rerun_max_cd_change"));
    EpisodeRecord& r = f.record;
    r.method = j.at("method").get<std::string>();
    r.threshold = j.at("threshold").get<float>();
    r.total = j.at("total").get<int>();
    r.rule = rule_from_string(j.at("rule").get<std::string>());
    r.wall_seconds = j.at("wall_seconds").get<double>();
    r.cpu_seconds = j.at("cpu_seconds").get<double>();
    f.scene_cpu_seconds = j.at("scene_cpu_seconds").get<double>();
    f.estimated = j.at("estimated").get<std::size_t>();
    f.reused = j.at("reused").get<std::size_t>();
    r.physics_seconds = j.at("physics_seconds").get<double>();
    r.render_seconds = j.at("render_seconds").get<double>();
    for (const json& o : j.at("objects")) {
      r.names.push_back(o.at("name").get<std::string>());
      r.categories.push_back(o.at("category").get<std::string>());
      r.evaluated.push_back(o.at("evaluated").get<bool>() ? 1 : 0);
      r.visible_at_start.push_back(o.at("visible_at_start").get<bool>() ? 1 : 0);
      r.floor_cd.push_back(number_from(o.at("floor_cd")));
      r.floor_cd_sq.push_back(number_from(o.at("floor_cd_sq")));
    }
    const std::size_t n = r.names.size();
    for (const json& x : j.at("isolated_cd")) r.isolated_cd.push_back(number_from(x));
    for (const json& x : j.at("isolated_cd_sq")) r.isolated_cd_sq.push_back(number_from(x));
    CLUTTEREST_CHECK(r.isolated_cd.empty() || (r.isolated_cd.size() == n && r.isolated_cd_sq.size() == n),
                     where + ": isolated scores must have one entry per object");
    for (const json& js : j.at("steps")) {
      StepRecord s;
      s.means = js.at("means").get<std::vector<float>>();
      s.pushable = js.at("pushable").get<std::vector<std::uint8_t>>();
      s.accepted = js.at("accepted").get<int>();
      s.candidates = js.at("candidates").get<int>();
      s.stop = js.at("stop").get<std::string>();
      if (!js.at("push").is_null()) s.push = clutterest_app::push_from_json(js.at("push"), where + ": push");
      s.status = js.at("status").get<std::string>();
      s.pushed_off = js.at("pushed_off").get<int>();
      s.fallbacks = js.value("fallbacks", 0);  // absent in episodes written before 2026-12-22
      // The push's effects: absent in episodes written before 2026-12-22 (and on steps without a push).
      s.target = js.value("target", -1);
      s.shift = js.value("shift", 0.0f);
      s.moved = js.value("moved", -1);
      s.mean_ties = js.value("mean_ties", 0);
      s.max_ties = js.value("max_ties", 0);
      s.min_ties = js.value("min_ties", 0);
      CLUTTEREST_CHECK(s.target >= -1 && s.target < static_cast<int>(n) && s.moved >= -1 &&
                           s.moved <= static_cast<int>(n) && s.mean_ties >= 0 && s.max_ties >= 0 && s.min_ties >= 0 &&
                           std::isfinite(s.shift) && s.shift >= 0.0f,
                       where + ": a step's push record (target, moved, ties, shift) is out of range");
      if (js.contains("segmentation")) {  // --segmentation auto only
        const json& g = js.at("segmentation");
        s.segments = g.at("segments").get<int>();
        s.unmatched = g.at("unmatched").get<int>();
        s.over_segmented = g.at("over_segmented").get<int>();
        s.under_segmented = g.at("under_segmented").get<int>();
        CLUTTEREST_CHECK(s.segments >= 0 && s.unmatched >= 0 && s.unmatched <= s.segments && s.over_segmented >= 0 &&
                             s.over_segmented <= static_cast<int>(n) && s.under_segmented >= 0 &&
                             s.under_segmented <= static_cast<int>(n),
                         where + ": a step's segmentation counts are out of range");
      }
      s.scene_cd = number_from(js.at("scene_cd"));
      s.scene_cd_sq = number_from(js.at("scene_cd_sq"));
      CLUTTEREST_CHECK(s.pushable.size() == s.means.size(), where + ": pushable/means sizes differ");
      const json &cd = js.at("cd"), &cd_sq = js.at("cd_sq"), &vis = js.at("visible"), &off = js.at("off_table"),
                 &state = js.at("state"), &vf = js.at("visible_fraction"), &u = js.at("uncertainty");
      CLUTTEREST_CHECK(cd.size() == n && cd_sq.size() == n && vis.size() == n && off.size() == n && state.size() == n &&
                           vf.size() == n && u.size() == n,
                       where + ": per-object arrays must have one entry per object");
      s.objects.resize(n);
      for (std::size_t k = 0; k < n; ++k) {
        ObjectStep& o = s.objects[k];
        o.cd = number_from(cd[k]);
        o.cd_sq = number_from(cd_sq[k]);
        o.visible = vis[k].get<int>() != 0;
        o.off_table = off[k].get<int>() != 0;
        o.state = score_state_from_string(state[k].get<std::string>(), where);
        o.visible_fraction = number_from(vf[k]);
        o.uncertainty = static_cast<float>(number_from(u[k]));
      }
      r.steps.push_back(std::move(s));
    }
    CLUTTEREST_CHECK(!r.steps.empty(), where + ": episode has no steps");
    return f;
  } catch (const json::exception& e) {
    throw clutterest::Error(where + ": malformed episode file: " + e.what());
  }
}

EpisodeFile read_episode(const std::string& path) {
  return episode_from_json(clutterest_app::read_json_file(path), "episode file '" + path + "'");
}

bool episode_done(const std::string& path, const std::string& key) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  try {
    const json j = clutterest_app::read_json_file(path);
    return j.is_object() && j.value("key", "") == key && j.contains("steps");
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace clutterest_experiment
