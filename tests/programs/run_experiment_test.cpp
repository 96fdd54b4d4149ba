// run_experiment: the episode's prefix rule (exact, against real reruns), the scoring, and tiny
// Bullet sweeps (valid results.json, resume skips finished episodes, shard + merge == unsharded).
#include "clutterest_experiment/episode.hpp"  // first: the estimators (policies.hpp)
#include "clutterest_experiment/advantage.hpp"
#include "clutterest_experiment/confirm.hpp"
#include "clutterest_experiment/dose.hpp"
#include "clutterest_experiment/plots.hpp"
#include "clutterest_experiment/report.hpp"
#include "clutterest_experiment/sweep.hpp"
#include "clutterest_experiment/sweep_data.hpp"

#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "clutterest/estimate/passthrough.hpp"
#include "clutterest/explore/scripted_world.hpp"
#include "clutterest/objects/primitives.hpp"
#include "clutterest_app/segmenting_world.hpp"

using namespace clutterest;
using namespace clutterest_experiment;
namespace fs = std::filesystem;

namespace {

// ScriptedWorld with the truth the evaluation needs (mask id k + 1 = object k).
struct TruthWorld {
  ScriptedWorld world;
  std::vector<ObjectModel> models;

  explicit TruthWorld(std::vector<ScriptedObject> objs) : world(std::move(objs)) {
    for (const ScriptedObject& o : world.objects) {
      ObjectModel m;
      m.name = o.kind == ScriptedObject::Kind::box ? "box" : "cylinder";
      m.category = m.name;
      m.mesh = o.kind == ScriptedObject::Kind::box ? make_box(o.size) : make_cylinder(0.5f * o.size.x(), o.size.z());
      models.push_back(m);
    }
  }
  Observation observe() { return world.observe(); }
  PushOutcome execute(const Push& p) { return world.execute(p); }
  int num_objects() const { return static_cast<int>(models.size()); }
  const ObjectModel& model(int i) const { return models[static_cast<std::size_t>(i)]; }
  Pose pose(int i) const {
    const ScriptedObject& o = world.objects[static_cast<std::size_t>(i)];
    return pose_from_xyz_yaw(Vec3(o.centre.x(), o.centre.y(), 0.5f * o.size.z()), o.yaw);
  }
  bool off_table(int) const { return false; }
};
static_assert(GroundTruthWorld<TruthWorld>);

std::vector<ScriptedObject> cluster() {
  return {ScriptedObject::box(Vec2(0.0f, 0.0f), Vec3(0.06f, 0.04f, 0.05f), 0.3f),
          ScriptedObject::box(Vec2(0.055f, 0.01f), Vec3(0.05f, 0.05f, 0.09f)),
          ScriptedObject::cylinder(Vec2(-0.05f, 0.05f), 0.05f, 0.07f),
          ScriptedObject::box(Vec2(0.15f, -0.12f), Vec3(0.04f, 0.08f, 0.03f), -0.5f)};
}

template <class Strategy>
using TestExplorer = InteractiveExplorer<PassthroughShape, PassthroughScale, RadialExpFusion, Strategy, WorkspaceClip>;

template <class Strategy>
EpisodeRecord run(const Strategy& strategy, ThresholdRule rule, float threshold, int total) {
  TestExplorer<Strategy> ex;
  ex.strategy = strategy;
  ex.settings.budget.threshold = threshold;
  ex.settings.budget.total = total;
  ex.settings.seed = 7;
  ex.settings.keep_maps = false;
  TruthWorld w(cluster());
  EpisodeSettings es;
  es.truth_points = 256;
  es.rule = rule;
  return run_episode(ex, w, es, "test");
}

void require_same_prefix(const EpisodeRecord& full, const EpisodeRecord& direct, int stop) {
  REQUIRE(static_cast<int>(direct.steps.size()) == stop + 1);
  for (int j = 0; j <= stop; ++j) {
    const StepRecord& a = full.steps[static_cast<std::size_t>(j)];
    const StepRecord& b = direct.steps[static_cast<std::size_t>(j)];
    REQUIRE(a.means == b.means);
    for (std::size_t k = 0; k < a.objects.size(); ++k) {
      REQUIRE(a.objects[k].cd == b.objects[k].cd);
      REQUIRE(a.objects[k].cd_sq == b.objects[k].cd_sq);
    }
    if (j < stop) {
      REQUIRE(a.push.has_value());
      REQUIRE(b.push.has_value());
      REQUIRE(a.push->start == b.push->start);
      REQUIRE(a.push->direction == b.push->direction);
    }
  }
}

// Thresholds that make the stop rule bite at different steps: the recorded means themselves.
std::vector<float> probe_thresholds(const EpisodeRecord& rec) {
  std::vector<float> t;
  for (const StepRecord& s : rec.steps)
    for (float m : s.means) t.push_back(std::nextafter(m, 2.0f));
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

}  // namespace

TEST_CASE("episode: a scored run has one record per step and exact step-0 scores") {
  const EpisodeRecord rec = run(UncertaintyGuidedPush{}, ThresholdRule::sorted_prefix, 0.0f, 3);
  REQUIRE(rec.num_objects() == 4);
  REQUIRE(rec.num_evaluated() == 4);
  REQUIRE(rec.steps.size() >= 2);
  REQUIRE(rec.steps.back().stop != "none");
  for (const StepRecord& s : rec.steps) {
    for (const ObjectStep& o : s.objects) {
      REQUIRE(std::isfinite(o.cd));
      REQUIRE(o.cd > 0.0);
      REQUIRE(o.cd < 0.05);
      REQUIRE(o.cd_sq > 0.0);
      REQUIRE(o.cd_sq <= o.cd * o.cd * 4.0 + 1e-9);  // loose: squared variant is of the same order
    }
  }
  // The baseline (budget 0) is step 0 of any run.
  const Outcome base = outcome_at(rec, rec.threshold, 0);
  REQUIRE(base.motions == 0);
  REQUIRE(base.before == base.after);
  const Outcome fin = outcome_at(rec, rec.threshold, rec.total);
  REQUIRE(fin.motions == static_cast<int>(rec.steps.size()) - 1);
}

TEST_CASE("episode: each push's record names its target, the objects it moved, the checker's shift and the ties") {
  // The clearance checker moves a start on the object back to free table, so the pushes move things.
  InteractiveExplorer<PassthroughShape, PassthroughScale, RadialExpFusion, UncertaintyGuidedPush, HeightMapClearance>
      ex;
  ex.settings.budget.threshold = 0.0f;
  ex.settings.budget.total = 3;
  ex.settings.seed = 7;
  ex.settings.keep_maps = false;
  TruthWorld w(cluster()), again(cluster());
  EpisodeSettings es;
  es.truth_points = 256;
  es.rule = ThresholdRule::sorted_prefix;
  const EpisodeRecord rec = run_episode(ex, w, es, "test");
  // The same run, recorded independently (the explorer is deterministic).
  clutterest_app::RecordingWorld<TruthWorld> rw{again};
  const ExplorationResult result = ex.run(rw);
  REQUIRE(result.steps.size() == rec.steps.size());
  int pushes = 0, moved_any = 0;
  for (std::size_t s = 0; s < rec.steps.size(); ++s) {
    const StepRecord& sr = rec.steps[s];
    const ExplorationStep& st = result.steps[s];
    REQUIRE(sr.push.has_value() == st.push.has_value());
    if (!st.push) {
      CHECK(sr.target == -1);
      CHECK(sr.moved == -1);
      continue;
    }
    ++pushes;
    const std::size_t e = static_cast<std::size_t>(st.push->object);
    CHECK(sr.target == st.estimates[e].instance - 1);
    CHECK(sr.shift == st.checks.back().shifted);
    int moved = 0;  // brute force: translation or rotation between the two snapshots
    for (std::size_t k = 0; k < rw.poses[s].size(); ++k) {
      const Eigen::Quaternionf qa(rw.poses[s][k].linear()), qb(rw.poses[s + 1][k].linear());
      moved += (rw.poses[s][k].translation() - rw.poses[s + 1][k].translation()).norm() > 0.005f ||
               qa.angularDistance(qb) > 5.0f * 3.14159265f / 180.0f;
    }
    CHECK(sr.moved == moved);
    moved_any += moved > 0;
    const ObjectFootprint& fp = st.uncertainty.objects[e];
    CHECK(sr.max_ties == std::count(fp.uncertainty.begin(), fp.uncertainty.end(), fp.max));
    CHECK(sr.min_ties == std::count(fp.uncertainty.begin(), fp.uncertainty.end(), fp.min));
    CHECK(sr.max_ties >= 1);
    int tied = 0;
    for (std::size_t j = 0; j < st.object_uncertainty.size(); ++j)
      tied += j != e && sr.pushable[j] && st.object_uncertainty[j] == st.object_uncertainty[e];
    CHECK(sr.mean_ties == tied);
  }
  REQUIRE(pushes >= 1);
  CHECK(moved_any >= 1);  // the scripted world moves what it pushes
  CHECK(std::any_of(rec.steps.begin(), rec.steps.end(), [](const StepRecord& r) { return r.shift > 0.0f; }));
  // Through the episode file and back; out-of-range values are refused.
  EpisodeFile f;
  f.record = rec;
  const json j = to_json(f);
  const EpisodeRecord back = episode_from_json(j, "test").record;
  for (std::size_t s = 0; s < rec.steps.size(); ++s) {
    CHECK(back.steps[s].target == rec.steps[s].target);
    CHECK(back.steps[s].moved == rec.steps[s].moved);
    CHECK(back.steps[s].shift == rec.steps[s].shift);
    CHECK(back.steps[s].max_ties == rec.steps[s].max_ties);
    CHECK(back.steps[s].min_ties == rec.steps[s].min_ties);
    CHECK(back.steps[s].mean_ties == rec.steps[s].mean_ties);
  }
  json bad = j;
  bad["steps"][0]["target"] = 99;
  CHECK_THROWS_WITH(episode_from_json(bad, "test"), Catch::Contains("push record"));
  bad = j;
  bad["steps"][0]["shift"] = -0.01;
  CHECK_THROWS_WITH(episode_from_json(bad, "test"), Catch::Contains("push record"));
  json old = j;  // an episode written before the push records: defaults
  for (json& st : old["steps"])
    for (const char* k : {"target", "moved", "shift", "mean_ties", "max_ties", "min_ties"}) st.erase(k);
  CHECK(episode_from_json(old, "test").record.steps[0].target == -1);
}

TEST_CASE("episode: every object on the table is scored, one without an estimate pays the penalty") {
  const EpisodeRecord rec = run(RandomPush{}, ThresholdRule::independent, 0.0f, 2);
  REQUIRE(rec.num_evaluated() == rec.num_objects());
  REQUIRE(rec.floor_cd.size() == static_cast<std::size_t>(rec.num_objects()));
  for (std::size_t s = 0; s < rec.steps.size(); ++s) {
    REQUIRE(std::isfinite(rec.steps[s].scene_cd));
    for (std::size_t k = 0; k < rec.steps[s].objects.size(); ++k) {
      const ObjectStep& o = rec.steps[s].objects[k];
      REQUIRE(std::isfinite(o.cd));
      REQUIRE(o.cd > rec.floor_cd[k] * 0.5);  // nothing scores far below the metric's floor
      REQUIRE(o.state == (o.visible ? ScoreState::estimated : ScoreState::missing));
      REQUIRE(std::isfinite(o.visible_fraction));
      if (o.visible) REQUIRE(o.visible_fraction > 0.0);
    }
  }
}

namespace {
// A segmenter that renames the renderer's ids (true id t -> to[t], 0 = dropped): segments whose
// truth is known exactly.
struct RenamingSegmenter {
  std::vector<std::uint16_t> to;
  InstanceMask operator()(const Observation& obs) const {
    InstanceMask m = obs.mask;
    for (std::uint16_t& v : m.data) v = v < to.size() ? to[v] : 0;
    return m;
  }
};

EpisodeRecord run_segmented(std::vector<std::uint16_t> to) {
  TestExplorer<RandomPush> ex;
  ex.settings.budget.total = 0;  // step 0 alone: the estimates do not depend on the ids' order
  ex.settings.seed = 7;
  ex.settings.keep_maps = false;
  TruthWorld w(cluster());
  clutterest_app::SegmentingWorld<TruthWorld, RenamingSegmenter> seen{w, RenamingSegmenter{std::move(to)}};
  static_assert(GroundTruthWorld<decltype(seen)>);
  EpisodeSettings es;
  es.truth_points = 256;
  return run_episode(ex, seen, es, "test");
}
}  // namespace

TEST_CASE("episode: with segmented masks each estimate scores as the object its segment matches") {
  const EpisodeRecord direct = run(RandomPush{}, ThresholdRule::independent, 0.0f, 0);
  REQUIRE(direct.steps.front().segments == -1);  // the renderer's masks: no segmentation counts
  // Segments renumbered in reverse: every object keeps its own score.
  const EpisodeRecord renamed = run_segmented({0, 4, 3, 2, 1});
  const StepRecord &a = direct.steps.front(), &b = renamed.steps.front();
  for (std::size_t k = 0; k < 4; ++k) {
    CHECK(b.objects[k].visible);
    CHECK(b.objects[k].cd == a.objects[k].cd);
    CHECK(b.objects[k].cd_sq == a.objects[k].cd_sq);
  }
  CHECK(b.scene_cd == a.scene_cd);
  CHECK(b.segments == 4);
  CHECK(b.unmatched == 0);
  CHECK(b.over_segmented == 0);
  CHECK(b.under_segmented == 0);
  // Objects 0 and 1 in one segment: it matches at most one of them, the other pays the penalty,
  // and both count as merged; the untouched objects score as before.
  const EpisodeRecord merged = run_segmented({0, 1, 1, 2, 3});
  const StepRecord& c = merged.steps.front();
  CHECK(c.segments == 3);
  CHECK(c.under_segmented == 2);
  CHECK((c.objects[0].visible ? 1 : 0) + (c.objects[1].visible ? 1 : 0) <= 1);
  for (std::size_t k = 2; k < 4; ++k) CHECK(c.objects[k].cd == a.objects[k].cd);
  // Object 3 dropped and a segment that matches nothing: the latter is the scene's points only.
  const EpisodeRecord dropped = run_segmented({0, 1, 2, 3, 0});
  const StepRecord& d = dropped.steps.front();
  CHECK_FALSE(d.objects[3].visible);
  CHECK(d.objects[3].state == ScoreState::missing);
  CHECK(d.unmatched == 0);
  // The counts through the episode file and back; out-of-range ones are refused.
  EpisodeFile f;
  f.record = merged;
  const json j = to_json(f);
  const StepRecord back = episode_from_json(j, "test").record.steps.front();
  CHECK(back.segments == 3);
  CHECK(back.under_segmented == 2);
  CHECK(back.unmatched == c.unmatched);
  f.record = direct;  // the renderer's masks: no counts written, none read
  CHECK_FALSE(to_json(f)["steps"][0].contains("segmentation"));
  CHECK(episode_from_json(to_json(f), "test").record.steps[0].segments == -1);
  json bad = j;
  bad["steps"][0]["segmentation"]["unmatched"] = 9;  // more than the segments
  CHECK_THROWS_WITH(episode_from_json(bad, "test"), Catch::Contains("segmentation counts"));
  CHECK(true_object(nullptr, 0, 3, 4) == 2);
  const std::vector<std::vector<int>> map = {{0, 2, 0}};
  CHECK(true_object(&map, 0, 1, 4) == 1);
  CHECK(true_object(&map, 0, 2, 4) == -1);  // matches nothing
  CHECK(true_object(&map, 0, 7, 4) == -1);  // not a segment of the view
  CHECK_THROWS_AS(true_object(&map, 1, 1, 4), Error);
}

TEST_CASE("episode: prefix rule equals a direct run at a higher threshold (guided, sorted prefix)") {
  const EpisodeRecord full = run(UncertaintyGuidedPush{}, ThresholdRule::sorted_prefix, 0.0f, 4);
  const std::vector<float> probes = probe_thresholds(full);
  REQUIRE(probes.size() >= 3);
  int distinct = 0, last = -1;
  for (float t : probes) {
    const int stop = stop_step(full, t, full.total);
    const EpisodeRecord direct = run(UncertaintyGuidedPush{}, ThresholdRule::sorted_prefix, t, 4);
    require_same_prefix(full, direct, stop);
    distinct += stop != last;
    last = stop;
  }
  REQUIRE(distinct >= 2);  // the probes really stopped at different steps
}

TEST_CASE("episode: prefix rule equals direct runs for threshold-free strategies and smaller budgets") {
  const EpisodeRecord full = run(ExposurePush{}, ThresholdRule::independent, 0.0f, 4);
  for (float t : probe_thresholds(full)) {
    const int stop = stop_step(full, t, full.total);
    require_same_prefix(full, run(ExposurePush{}, ThresholdRule::independent, t, 4), stop);
  }
  for (int total = 0; total < 4; ++total) {
    const int stop = stop_step(full, full.threshold, total);
    REQUIRE(stop == std::min(total, static_cast<int>(full.steps.size()) - 1));
    require_same_prefix(full, run(ExposurePush{}, ThresholdRule::independent, 0.0f, total), stop);
  }
}

TEST_CASE("episode: stop_step rejects what the prefix rule cannot answer") {
  EpisodeRecord rec = run(RandomPush{}, ThresholdRule::independent, 0.1f, 1);
  REQUIRE_THROWS_AS(stop_step(rec, 0.05f, 1), Error);  // below the recorded threshold
  REQUIRE_THROWS_AS(stop_step(rec, 0.1f, 2), Error);   // above the recorded budget
  rec.rule = ThresholdRule::dependent;
  REQUIRE_THROWS_AS(stop_step(rec, 0.2f, 1), Error);
  REQUIRE_NOTHROW(stop_step(rec, 0.1f, 1));
}

TEST_CASE("sweep: work items, sharding and file names") {
  SweepSettings s;
  s.scenes = 2;
  s.difficulties = {"hard", "easy"};
  s.methods = {"baseline", "random", "guided"};
  const auto items = work_items(s);
  REQUIRE(items.size() == 2 * 2 * 2);           // baseline rides on the push methods' step 0
  REQUIRE(items.front().difficulty == "easy");  // canonical difficulty order
  REQUIRE(items.front().path("o") == "o/episodes/easy/scene_000/random.json");
  s.methods = {"baseline"};
  REQUIRE(work_items(s).size() == 4);
  REQUIRE(scene_seed(1, "easy", 0) != scene_seed(1, "easy", 1));
  REQUIRE(scene_seed(1, "easy", 0) != scene_seed(1, "hard", 0));
  s.methods = {"bogus"};
  REQUIRE_THROWS_AS(s.validate(), Error);
}

TEST_CASE("sweep: a noisy sensor's frames are smoothed by default, and the run key says how") {
  SweepSettings s;
  CHECK(depth_processing(s).empty());  // exact depth: the frames as rendered
  CHECK_FALSE(run_config(s).contains("depth_processing"));
  s.sensor = "realistic";
  const clutterest::DepthProcessing p = depth_processing(s);
  REQUIRE(p.filter);
  CHECK(p.filter->radius == 4);
  CHECK_FALSE(p.completion);
  CHECK(run_config(s).at("depth_processing") == json{{"filter", 4}, {"completion", false}});
  s.depth_completion = true;
  s.depth_filter = 0;
  CHECK(run_config(s).at("depth_processing") == json{{"filter", 0}, {"completion", true}});
  s.depth_filter = 40;
  CHECK_THROWS_AS(s.validate(), Error);
}

TEST_CASE("sweep: --segmentation auto enters the run key, and its masks claim a band for the completion") {
  SweepSettings s;
  CHECK_FALSE(run_config(s).contains("segmentation"));  // the renderer's masks, as in every earlier sweep
  s.segmentation = "auto";
  CHECK(run_config(s).at("segmentation") == "auto");
  s.sensor = "realistic";
  s.depth_completion = true;
  const clutterest::DepthProcessing p = depth_processing(s);
  REQUIRE(p.completion);
  CHECK(p.completion->band == 1);
  s.segmentation = "given";
  CHECK(depth_processing(s).completion->band == 0);
  s.segmentation = "pcl";
  CHECK_THROWS_WITH(s.validate(), Catch::Contains("unknown segmentation 'pcl'"));
}

TEST_CASE("methods: one table, every strategy with and without memory under its own name") {
  const auto& t = method_table();
  REQUIRE(all_methods().size() == t.size());
  std::set<std::string> names;
  for (const Method& m : t) {
    CHECK(names.insert(m.name).second);  // unique
    CHECK(method_label(m.name) == m.label);
    CHECK(uses_memory(m.name) == m.memory);
    CHECK(m.name.ends_with("-memory") == (m.memory && m.name != "memory-guided"));
    if (m.twin.empty()) {
      // Only the baseline (no pushes) and MemoryGuidedPush (it needs the memory) have no twin.
      CHECK((m.name == "baseline" || m.name == "memory-guided"));
      continue;
    }
    const Method& tw = find_method(m.twin);
    CHECK(tw.twin == m.name);  // symmetric
    CHECK(tw.memory != m.memory);
    CHECK(tw.strategy == m.strategy);
    CHECK((m.memory ? m.name == tw.name + "-memory" : tw.name == m.name + "-memory"));
    // The same strategy and settings, so that the pair differs by the memory alone.
    const Strategy a = make_strategy(m.name), b = make_strategy(tw.name);
    CHECK(a.policy.index() == b.policy.index());
    CHECK(threshold_rule(a) == threshold_rule(b));
    if (a.holds<RandomPush>()) {
      CHECK(a.get<RandomPush>().settings.start == b.get<RandomPush>().settings.start);
      CHECK(a.get<RandomPush>().settings.num_candidates == b.get<RandomPush>().settings.num_candidates);
    }
    if (a.holds<UncertaintyGuidedPush>()) {
      CHECK(a.get<UncertaintyGuidedPush>().settings.reading == b.get<UncertaintyGuidedPush>().settings.reading);
      CHECK(a.get<UncertaintyGuidedPush>().settings.target == b.get<UncertaintyGuidedPush>().settings.target);
    }
  }
  for (const char* m : {"random", "random-region", "guided", "guided-fig4", "exposure", "guided-random-aim",
                        "random-target", "random-target-fig4", "random-target-random-aim", "guided-exposure-aim"}) {
    CHECK(names.count(m) == 1);
    CHECK(names.count(std::string(m) + "-memory") == 1);
  }
  CHECK(make_strategy("random-region-memory").get<RandomPush>().settings.start == RandomPush::Start::region);
  CHECK(make_strategy("guided-fig4-memory").get<UncertaintyGuidedPush>().settings.reading ==
        UncertaintyGuidedPush::Reading::figure4);
  using G = UncertaintyGuidedPush;
  // The controls: {method, target, reading, threshold rule}.
  const std::tuple<const char*, G::Target, G::Reading, ThresholdRule> cells[] = {
      {"guided", G::Target::uncertainty, G::Reading::equations, ThresholdRule::sorted_prefix},
      {"guided-fig4", G::Target::uncertainty, G::Reading::figure4, ThresholdRule::sorted_prefix},
      {"guided-random-aim", G::Target::uncertainty, G::Reading::random, ThresholdRule::sorted_prefix},
      {"random-target", G::Target::random, G::Reading::equations, ThresholdRule::dependent},
      {"random-target-fig4", G::Target::random, G::Reading::figure4, ThresholdRule::dependent},
      {"random-target-random-aim-memory", G::Target::random, G::Reading::random, ThresholdRule::dependent},
      {"guided-exposure-aim-memory", G::Target::uncertainty, G::Reading::exposure, ThresholdRule::sorted_prefix}};
  for (const auto& [m, target, reading, rule] : cells) {
    const Strategy st = make_strategy(m);
    REQUIRE(st.holds<G>());
    CHECK(st.get<G>().settings.target == target);
    CHECK(st.get<G>().settings.reading == reading);
    CHECK(threshold_rule(st) == rule);
  }
  CHECK(make_strategy("baseline").holds<NoPush>());
  // The labels the reports print, as they were when the table was written by hand.
  const std::pair<const char*, const char*> labels[] = {
      {"baseline", "Baseline (no push)"},
      {"random", "RandomPush"},
      {"guided-memory", "UncertaintyGuidedPush + memory"},
      {"exposure", "ExposurePush (new)"},
      {"memory-guided", "MemoryGuidedPush + memory"},
      {"guided-fig4", "UncertaintyGuidedPush, Fig. 4 reading"},
      {"random-region-memory", "RandomPush, start anywhere in the heap + memory"},
      {"guided-random-aim", "Eq. (8) target, random aim"},
      {"random-target-random-aim", "random target, random aim (guided's eligibility)"},
      {"guided-exposure-aim-memory", "Eq. (8) target, exposure aim (ours) + memory"}};
  for (const auto& [m, label] : labels) CHECK(method_label(m) == label);
  CHECK(t.size() == 22);
  CHECK_THROWS_WITH(find_method("guided-memroy"),
                    Catch::Contains("unknown method 'guided-memroy'") && Catch::Contains("random-region-memory"));
  CHECK_THROWS_AS(uses_memory("bogus"), Error);
  CHECK(memory_twin("guided") == "guided-memory");
}

namespace {
// A strategy only this test knows, with a preset: one entry in the programs' type list must give
// it flags, help, methods with their memory twins, labels and its own stop-rule replay.
struct SidestepPush {
  static constexpr std::string_view name = "test-sidestep";
  static constexpr std::string_view label = "Sidestep (test only)";
  struct Settings {
    float distance = 0.15f;
  };
  Settings settings;
  static std::vector<Preset<SidestepPush>> presets() {
    return {
        {"test-sidestep-short", "Sidestep, 5 cm (test only)", [](SidestepPush& p) { p.settings.distance = 0.05f; }}};
  }
  std::vector<Push> candidates(const PushContext&) const { return {}; }
  ThresholdDependence threshold_dependence() const { return ThresholdDependence::dependent; }
};
}  // namespace

TEST_CASE("methods: a new strategy reaches every program's flags, help and methods through one type-list entry") {
  using Extended = clutterest_app::StrategyOf<SidestepPush>;
  const std::vector<std::string> flags = Extended::flags();
  const std::vector<std::string> programs = clutterest_app::strategy_flags();
  REQUIRE(flags.size() == programs.size() + 2);
  CHECK(std::equal(programs.begin(), programs.end(), flags.begin()));  // the others unchanged, in order
  CHECK(flags[flags.size() - 2] == "test-sidestep");
  CHECK(flags.back() == "test-sidestep-short");
  CHECK_THAT(Extended::help(), Catch::Contains("test-sidestep-short (Sidestep, 5 cm (test only))"));
  CHECK_THROWS_WITH(Extended("test-sidestp"), Catch::Contains("test-sidestep-short"));
  const Extended s("test-sidestep-short");
  REQUIRE(s.holds<SidestepPush>());
  CHECK(s.get<SidestepPush>().settings.distance == 0.05f);
  CHECK(threshold_rule(Strategy("none")) == ThresholdRule::independent);
  CHECK(Extended("test-sidestep").threshold_dependence() == ThresholdRule::dependent);  // its own declaration

  const std::vector<Method> t = MethodsOf<Extended>::table();
  const std::vector<Method>& base = method_table();
  REQUIRE(t.size() == base.size() + 4);
  for (std::size_t i = 0; i < base.size(); ++i) {
    CHECK(t[i].name == base[i].name);
    CHECK(t[i].label == base[i].label);
  }
  const Method* m[4] = {&t[base.size()], &t[base.size() + 1], &t[base.size() + 2], &t[base.size() + 3]};
  CHECK(m[0]->name == "test-sidestep");
  CHECK(m[0]->label == "Sidestep (test only)");
  CHECK_FALSE(m[0]->memory);
  CHECK(m[0]->twin == "test-sidestep-memory");
  CHECK(m[1]->name == "test-sidestep-memory");
  CHECK(m[1]->label == "Sidestep (test only) + memory");
  CHECK(m[1]->memory);
  CHECK(m[1]->strategy == "test-sidestep");
  CHECK(m[2]->name == "test-sidestep-short");
  CHECK(m[3]->twin == "test-sidestep-short");
  CHECK(Extended(m[3]->strategy).get<SidestepPush>().settings.distance == 0.05f);
}

// ---- tiny Bullet sweeps ----

namespace {

SweepSettings tiny(const std::string& out) {
  SweepSettings s;
  s.out = out;
  s.difficulties = {"easy"};
  s.scenes = 1;
  s.num_objects = 3;
  s.total = 1;
  s.thresholds = {0.1f, 0.3f};
  s.threads = 1;
  s.truth_points = 256;
  s.progress = false;
  s.estimator = "prism";  // independent of the shipped model file
  return s;
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(CLUTTEREST_BINARY_DIR) / "test_scratch" / ("run_experiment_" + name);
  fs::remove_all(p);
  return p;
}

}  // namespace

TEST_CASE("sweep: with a realistic sensor the push checks do not take its lost pixels for obstacles") {
  const fs::path out = scratch("tiny_realistic");
  SweepSettings s = tiny(out.string());
  s.methods = {"random"};
  s.sensor = "realistic";
  s.isolated = false;
  s.thresholds = {0.01f};  // below every object's uncertainty: the run must push
  (void)run_sweep(s);
  const json ep = clutterest_app::read_json_file((out / "episodes/easy/scene_000/random.json").string());
  REQUIRE(ep.at("steps").size() >= 1);
  // RandomPush draws 64 candidates over three objects: with lost pixels taken as obstacles
  // (the height-map check's default for unknown cells) every one of them was refused.
  CHECK(ep.at("steps")[0].at("stop") != "no_feasible_push");
  CHECK(ep.at("steps")[0].at("push").is_object());
}

TEST_CASE("sweep: a tiny sweep writes valid results and a rerun skips the finished scene") {
  const fs::path out = scratch("tiny");
  SweepSettings s = tiny(out.string());
  s.methods = {"baseline", "random"};
  const RunSummary first = run_sweep(s);
  REQUIRE(first.items == 1);
  REQUIRE(first.ran == 1);
  REQUIRE(fs::is_regular_file(out / "episodes/easy/scene_000/random.json"));
  {  // The scene's first episode (here a push method's) carries the rerun without pushes.
    const json ep = clutterest_app::read_json_file((out / "episodes/easy/scene_000/random.json").string());
    REQUIRE(ep["rerun_better_rate"].is_number());
    CHECK(ep["rerun_better_rate"].get<double>() == 0.0);
    CHECK(ep["rerun_max_cd_change"].get<double>() == 0.0);
  }

  const SweepData d = load_sweep({out.string()});
  REQUIRE(d.warnings.empty());
  const Report rep = write_report(out.string(), d, s.methods, false);
  const json rows = clutterest_app::read_json_file((out / "results.json").string());
  REQUIRE(rows.is_array());
  REQUIRE(rows.size() == 8);  // (easy, pooled) x (baseline, random) x 2 thresholds
  for (const json& r : rows) {
    for (const char* k :
         {"difficulty", "method", "threshold", "scenes", "cd_mean", "cd_sq_mean", "better_rate", "motions"})
      REQUIRE(r.contains(k));
    REQUIRE(r["scenes"] == 1);
    REQUIRE(r["cd_mean"].get<double>() > 0.0);
    REQUIRE(r["better_rate"].get<double>() >= 0.0);
    REQUIRE(r["better_rate"].get<double>() <= 1.0);
    if (r["method"] == "baseline") {
      REQUIRE(r["motions"].get<double>() == 0.0);
      REQUIRE(r["better_rate"].get<double>() == 0.0);
    } else {
      REQUIRE(r["motions"].get<double>() <= 1.0);
      // The paired difference over the same (one) scene is the difference of the two means.
      const json* base = nullptr;
      for (const json& b : rows)
        if (b["method"] == "baseline" && b["difficulty"] == r["difficulty"] && b["threshold"] == r["threshold"])
          base = &b;
      REQUIRE(base);
      const json& p = r.at("cd_minus_baseline");
      CHECK(p["mean"].get<double>() ==
            Approx(r["cd_mean"].get<double>() - (*base)["cd_mean"].get<double>()).margin(1e-12));
      CHECK(p["lo"].get<double>() <= p["mean"].get<double>());
      CHECK(p["hi"].get<double>() >= p["mean"].get<double>());
      CHECK_FALSE(r.contains("cd_minus_random"));
    }
  }
  REQUIRE(fs::is_regular_file(out / "tables.md"));
  {
    std::ifstream t((out / "tables.md").string());
    const std::string md((std::istreambuf_iterator<char>(t)), std::istreambuf_iterator<char>());
    CHECK_THAT(md, Catch::Contains("Paired differences on the same scenes"));
  }
  REQUIRE(fs::is_regular_file(out / "scenes.csv"));
  {  // The figures: data files and the gnuplot commands, which name the source tree's scripts.
    const std::string scripts = plot_scripts_dir();
    REQUIRE(fs::is_regular_file(fs::path(scripts) / "tradeoff.gp"));
    const Report with_plots = write_report(out.string(), d, s.methods, true);
    REQUIRE(fs::is_regular_file(out / "plots/fig7.dat"));
    std::ifstream t((out / "plots/gnuplot.sh").string());
    const std::string sh((std::istreambuf_iterator<char>(t)), std::istreambuf_iterator<char>());
    CHECK_THAT(sh, Catch::Contains((fs::path(scripts) / "fig7.gp").string()));
    CHECK_THAT(sh, Catch::Contains("array labels[1] = [\"RandomPush\"]"));
    if (with_plots.warnings.empty()) CHECK(with_plots.pngs.size() == 2);  // gnuplot ran: fig7, tradeoff
  }

  const auto stamp = fs::last_write_time(out / "episodes/easy/scene_000/random.json");
  const RunSummary again = run_sweep(s);
  REQUIRE(again.items == 1);
  REQUIRE(again.skipped == 1);
  REQUIRE(again.ran == 0);
  REQUIRE(fs::last_write_time(out / "episodes/easy/scene_000/random.json") == stamp);

  // Another run configuration in the same directory is refused.
  SweepSettings other = s;
  other.total = 2;
  REQUIRE_THROWS_AS(run_sweep(other), Error);
}

TEST_CASE("sweep: with a noisy sensor every method's step 0 sees the same frame, whichever carries the rerun") {
  const fs::path out = scratch("realistic_pairing");
  SweepSettings s = tiny(out.string());
  s.sensor = "realistic";
  s.methods = {"random", "guided"};
  REQUIRE(run_sweep(s).ran == 2);
  const json a = clutterest_app::read_json_file((out / "episodes/easy/scene_000/random.json").string());
  const json b = clutterest_app::read_json_file((out / "episodes/easy/scene_000/guided.json").string());
  REQUIRE((a["rerun_better_rate"].is_number() || b["rerun_better_rate"].is_number()));  // one carries the rerun
  CHECK(a["steps"][0]["cd"] == b["steps"][0]["cd"]);                                    // Baseline is step 0 of either
  CHECK(a["steps"][0]["means"] == b["steps"][0]["means"]);
  // The rerun's second view draws a new frame's noise (frame 1): unlike exact depth, its estimates
  // need not repeat; what it measures is then the sensor noise's own effect.
  for (const json* e : {&a, &b})
    if ((*e)["rerun_better_rate"].is_number()) CHECK((*e)["rerun_max_cd_change"].get<double>() >= 0.0);
}

TEST_CASE("sweep: --viewer writes one page per episode and leaves every record as it was") {
  const fs::path plain = scratch("viewer_off"), with = scratch("viewer_on");
  SweepSettings s = tiny(plain.string());
  s.methods = {"random"};
  s.isolated = false;
  run_sweep(s);
  s.out = with.string();
  s.viewer = true;
  run_sweep(s);
  const std::string rel = "episodes/easy/scene_000/random.json";
  json a = clutterest_app::read_json_file((plain / rel).string()),
       b = clutterest_app::read_json_file((with / rel).string());
  REQUIRE(a["key"] == b["key"]);  // output only: the same run key
  // Everything but the clocks is the same.
  std::function<void(json&)> drop_clocks = [&](json& j) {
    if (j.is_object()) {
      for (auto it = j.begin(); it != j.end();) {
        if (it.key().find("seconds") != std::string::npos)
          it = j.erase(it);
        else
          drop_clocks(*it++);
      }
    } else if (j.is_array()) {
      for (json& e : j) drop_clocks(e);
    }
  };
  drop_clocks(a);
  drop_clocks(b);
  CHECK(a == b);
  REQUIRE_FALSE(fs::exists(plain / "viewer"));
  const fs::path page = with / "viewer" / "easy_scene_000_random.html";
  REQUIRE(fs::is_regular_file(page));
  std::ifstream t(page.string());
  const json d = clutterest_app::read_viewer_data(std::string((std::istreambuf_iterator<char>(t)), {}));
  const EpisodeRecord rec = episode_from_json(clutterest_app::read_json_file((with / rel).string()), rel).record;
  REQUIRE(d["steps"].size() == rec.steps.size());
  REQUIRE(d["objects"].size() == rec.names.size());
  for (std::size_t k = 0; k < rec.names.size(); ++k) CHECK(d["objects"][k]["name"] == rec.names[k]);
  for (std::size_t st = 0; st < rec.steps.size(); ++st) {
    const json& js = d["steps"][st];
    REQUIRE(js.contains("map"));  // the explorer kept its maps for the page
    REQUIRE(js.contains("push") == rec.steps[st].push.has_value());
    if (rec.steps[st].push) {
      for (int i = 0; i < 3; ++i)
        CHECK(js["push"]["start"][i].get<float>() == Approx(rec.steps[st].push->start[i]).margin(1e-6));
      if (rec.steps[st].status == "executed") CHECK(!js["push"]["path"].empty());  // the arm's simulated sweep
    }
  }
}

TEST_CASE("sweep: the guided push's controls give the advantage table and what their pushes did") {
  const fs::path out = scratch("advantage");
  SweepSettings s = tiny(out.string());
  s.methods = {"guided", "guided-random-aim", "random-target", "random-target-random-aim"};
  s.thresholds = {0.0f};
  s.total = 2;
  s.isolated = false;
  run_sweep(s);
  const SweepData d = load_sweep({out.string()});
  REQUIRE(d.warnings.empty());
  for (const auto& m : s.methods) {
    const PushEffects e = push_effects(d, m, "easy", 0.0f, 2);
    const EpisodeRecord* rec = record_of(d.episodes.at("easy").at(0), m, 0.0f);
    REQUIRE(rec);
    int pushes = 0;
    for (std::size_t j = 0; j + 1 < rec->steps.size(); ++j) pushes += rec->steps[j].push.has_value();
    CHECK(e.pushes == pushes);
    CHECK(e.targeted <= e.pushes);
    CHECK(e.max_ties >= e.pushes);  // at least the arg-max pixel itself
  }
  const std::string md = advantage_markdown(d, s.methods, 2);
  CHECK_THAT(md, Catch::Contains("Where the advantage comes from"));
  CHECK_THAT(md, Catch::Contains("| guided-random-aim | Eq. (8) | random aim |"));
  CHECK_THAT(md, Catch::Contains("guided - random-target |"));
  CHECK_THAT(md, Catch::Contains("guided - guided-random-aim |"));
  CHECK_FALSE(Catch::contains(md, "(with memory)"));
  CHECK(advantage_markdown(d, {"guided"}, 2).empty());  // one cell is no design
}

TEST_CASE("sweep: shards merged equal the unsharded run") {
  const fs::path whole = scratch("whole"), a = scratch("shard_a"), b = scratch("shard_b"), merged = scratch("merged");
  SweepSettings s = tiny(whole.string());
  s.scenes = 2;
  s.methods = {"baseline"};
  run_sweep(s);
  write_report(whole.string(), load_sweep({whole.string()}), s.methods, false);

  SweepSettings sa = s, sb = s;
  sa.out = a.string(), sa.shard_index = 0, sa.shard_count = 2;
  sb.out = b.string(), sb.shard_index = 1, sb.shard_count = 2;
  REQUIRE(run_sweep(sa).ran == 1);
  REQUIRE(run_sweep(sb).ran == 1);
  const SweepData d = load_sweep({a.string(), b.string()}, merged.string());
  write_report(merged.string(), d, s.methods, false);
  REQUIRE(fs::is_regular_file(merged / "episodes/easy/scene_001/baseline.json"));
  // The baseline's rerun without pushes: nothing moved, so nothing is "better".
  for (const char* sc : {"scene_000", "scene_001"}) {
    const json base = clutterest_app::read_json_file((whole / "episodes/easy" / sc / "baseline.json").string());
    REQUIRE(base["rerun_better_rate"].get<double>() == 0.0);
    REQUIRE(base["rerun_max_cd_change"].get<double>() == 0.0);
  }

  const json w = clutterest_app::read_json_file((whole / "results.json").string());
  const json m = clutterest_app::read_json_file((merged / "results.json").string());
  REQUIRE(w.size() == 4);  // (easy, pooled) x 2 thresholds
  REQUIRE(w == m);
}

TEST_CASE("estimate cache: bit-identical partial clouds reuse their estimates, others do not") {
  EstimateCache cache;
  Cloud a(3, 4);
  a << 0, 1, 2, 3, 0, 1, 2, 3, 0, 0, 0, 1;
  Cloud b = a;
  b(2, 3) = std::nextafter(1.0f, 2.0f);  // one ulp away
  ScaleEstimate s;
  s.factors = Vec3(0.5f, 0.6f, 0.7f);
  s.uncertainty = 0.2f;
  ShapeEstimate sh;
  sh.points = a;
  sh.uncertainty = Scalars::Constant(4, 0.1f);
  REQUIRE_FALSE(cache.scale(a).has_value());
  cache.put_scale(a, s);
  cache.put_shape(a, s, sh);
  REQUIRE(cache.scale(a).has_value());
  REQUIRE(cache.scale(a)->factors == s.factors);
  REQUIRE(cache.shape(a, s).has_value());
  REQUIRE(cache.shape(a, s)->points == a);
  REQUIRE_FALSE(cache.scale(b).has_value());
  ScaleEstimate s2 = s;
  s2.factors.x() = 0.51f;
  REQUIRE_FALSE(cache.shape(a, s2).has_value());
  const auto st = cache.stats();
  REQUIRE(st.scale_hits == 2);
  REQUIRE(st.shape_hits == 2);
  REQUIRE(st.scale_misses == 2);
  REQUIRE(st.shape_misses == 1);
}

TEST_CASE("checker: pushes whose sweep passes the arm's dead zone are rejected") {
  Checker c = make_checker("workspace", Vec2(-0.38f, 0.0f), 0.15f);
  Push p;
  p.start = Vec3(-0.2f, 0.1f, 0.02f);
  p.direction = Vec3(-1.0f, 0.0f, 0.0f);  // passes 0.1 m from the base
  p.distance = 0.3f;
  REQUIRE(c.keep_out.distance(p) == Approx(0.1f));
  p.direction = Vec3(1.0f, 0.0f, 0.0f);  // away from it: the start is nearest
  REQUIRE(c.keep_out.distance(p) == Approx(std::hypot(0.18f, 0.1f)));
  // Through check(): an empty scene, workspace clip, then the dead zone.
  std::vector<ObjectEstimate> none;
  HeightMap hm;
  hm.height = Image<float>(hm.grid.width, hm.grid.height, 0.0f);
  hm.instance = Image<std::uint16_t>(hm.grid.width, hm.grid.height, 0);
  UncertaintyMap um;
  std::vector<int> counts;
  const PushContext ctx{none, hm, um, counts, 0, PushBudget{}, 0};
  REQUIRE(c.check(p, ctx).feasible);
  p.start = Vec3(-0.3f, 0.05f, 0.02f);
  const FeasibilityResult r = c.check(p, ctx);
  REQUIRE_FALSE(r.feasible);
  REQUIRE(r.reason.find("keep-out") != std::string::npos);
}

// ---- the pre-registered confirmation ----

namespace {
fs::path write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p.string()) << text;
  return p;
}
}  // namespace

TEST_CASE("confirm: the committed protocol reads, broken ones are refused with the reason") {
  const Protocol p = read_protocol(std::string(CLUTTEREST_SOURCE_DIR) + "/docs/confirmation/2026-12-21/protocol.json");
  CHECK(p.seed == 20261221u);
  REQUIRE(p.parts.size() == 2);
  CHECK(p.parts[0].scenes == 50);
  CHECK(p.parts[1].scenes == 30);
  CHECK(p.primary.a == "guided-memory");
  CHECK(p.primary.b == "random-memory");
  CHECK(p.primary_k == 6);
  CHECK(p.budgets == std::vector<int>{2, 4, 6, 10});
  SweepSettings base;
  base.out = "x";
  const SweepSettings hard = p.sweep(p.parts[0], base);
  CHECK(hard.difficulties == std::vector<std::string>{"hard"});
  CHECK(hard.scenes == 50);
  CHECK(hard.total == 10);
  CHECK(hard.thresholds == std::vector<float>{0.0f});  // the stop rule never ends a run
  CHECK(hard.seed == 20261221u);

  const fs::path dir = scratch("protocols");
  const std::string ok = R"({"name": "t", "seed": 5, "parts": [{"difficulty": "easy", "scenes": 2}],
    "methods": ["random", "guided"], "budgets": [1, 2], "primary": {"a": "guided", "b": "random"},
    "primary_k": 2, "best": "guided", "reference": "random"})";
  CHECK_NOTHROW(read_protocol(write_file(dir / "ok.json", ok).string()));
  auto refused = [&](const std::string& name, const std::string& text, const std::string& why) {
    CHECK_THROWS_WITH(read_protocol(write_file(dir / name, text).string()), Catch::Contains(why));
  };
  refused("truncated.json", ok.substr(0, ok.size() / 2), "truncated.json");
  std::string bad = ok;
  refused("method.json", bad.replace(bad.find("\"guided\", \"b\""), 8, "\"guidde\""), "uses a method not run");
  bad = ok;
  refused("budgets.json", bad.replace(bad.find("[1, 2]"), 6, "[2, 1]"), "ascending");
  bad = ok;
  refused("k.json", bad.replace(bad.find("\"primary_k\": 2"), 14, "\"primary_k\": 3"), "primary_k");
  bad = ok;
  refused("part.json", bad.replace(bad.find("\"easy\""), 6, "\"medium\""), "unknown difficulty");
  refused("missing.json", R"({"name": "t"})", "missing.json");

  // The next registered confirmation: the Eq. (8) target with a random aim, against memory twins.
  const Protocol next =
      read_protocol(std::string(CLUTTEREST_SOURCE_DIR) + "/docs/confirmation/2026-12-23/protocol.json");
  CHECK(next.seed == 20261223u);
  CHECK(next.primary.a == "guided-random-aim-memory");
  CHECK(next.primary.b == "random-memory");
  CHECK(next.best == "guided-random-aim-memory");

  // The dose-response's registered protocol: no best strategy, a dose over three levels.
  const Protocol dose = read_protocol(std::string(CLUTTEREST_SOURCE_DIR) + "/docs/dose/2026-12-22/protocol.json");
  CHECK(dose.seed == 20261222u);
  CHECK(dose.best.empty());
  REQUIRE(dose.dose.has_value());
  CHECK(dose.dose->levels == std::vector<std::string>{"sparse", "hard", "corner"});
  CHECK(dose.dose->k == 6);
  CHECK(dose.budgets == std::vector<int>{2, 4, 6});
}

TEST_CASE("confirm: paired tests equal the sweep's paired differences, Holm orders the budgets") {
  const fs::path out = scratch("confirm");
  SweepSettings s = tiny(out.string());
  s.scenes = 2;
  s.methods = {"baseline", "random", "guided"};
  s.thresholds = {0.0f};
  s.total = 2;
  s.isolated = false;
  run_sweep(s);
  const SweepData d = load_sweep({out.string()});
  const std::vector<PairedTest> t = paired_tests(d, "easy", "guided", "random", {1, 2}, 0.05);
  REQUIRE(t.size() == 2);
  for (const PairedTest& x : t) {
    CHECK(x.scenes == 2);
    const clutterest::Interval iv = paired_cd(d, "easy", "guided", "random", 0.0f, x.k);
    CHECK(x.diff.mean == Approx(iv.mean).margin(1e-12));
    CHECK(x.cd_a - x.cd_b == Approx(x.diff.mean).margin(1e-12));
    CHECK(x.wilcoxon.n <= 2);
    CHECK((std::isnan(x.wilcoxon.p) || x.p_holm >= x.wilcoxon.p));
    CHECK(x.holm_diff.lo <= x.diff.lo + 1e-12);  // a level of at least 95 %: no narrower
    CHECK(x.holm_diff.hi >= x.diff.hi - 1e-12);
    CHECK(x.motions_a <= x.k);
  }
  // The smaller p is tested at alpha / 2, the other at alpha.
  const std::size_t first = t[0].wilcoxon.p <= t[1].wilcoxon.p || std::isnan(t[1].wilcoxon.p) ? 0 : 1;
  CHECK(t[first].holm_level == Approx(0.975));
  CHECK(t[1 - first].holm_level == Approx(0.95));

  Protocol p;
  p.name = "tiny";
  p.seed = s.seed;
  p.parts = {{"easy", 2}};
  p.methods = {"random", "guided"};
  p.budgets = {1, 2};
  p.primary = {"guided", "random", {"pooled"}};
  p.primary_k = 2;
  p.best = "guided";
  p.reference = "random";
  p.validate();
  const Confirmation c = confirmation_report(d, p);
  // The verdict comes first, whatever it says.
  CHECK_THAT(c.markdown, Catch::StartsWith("# Confirmation tiny\n\n**"));
  CHECK_THAT(c.markdown, Catch::Contains("primary: guided - random at k = 2"));
  CHECK(c.report["all_met"].get<bool>() == c.all_met);
  CHECK(c.report["tests"].size() == 2);
}

TEST_CASE("confirm: the dose-response pairs each level as the sweep does and fits the scenes' points") {
  const fs::path out = scratch("dose");
  SweepSettings s = tiny(out.string());
  s.difficulties = {"easy", "corner"};  // 3 objects each; corner keeps two walls
  s.scenes = 2;
  s.methods = {"baseline", "random", "guided"};
  s.thresholds = {0.0f};
  s.total = 2;
  s.isolated = false;
  run_sweep(s);
  const SweepData d = load_sweep({out.string()});
  const DoseResponse r = dose_response(d, "guided", "random", 2, {"easy", "corner"}, 3, 500);
  REQUIRE(r.levels.size() == 2);
  REQUIRE(r.occlusion.size() == 4);
  for (std::size_t i = 0; i < r.levels.size(); ++i) {
    const auto& lv = r.levels[i];
    CHECK(lv.scenes == 2);
    const clutterest::Interval iv = paired_cd(d, lv.difficulty, "guided", "random", 0.0f, 2);
    CHECK(lv.diff.mean == Approx(iv.mean).margin(1e-12));
    CHECK(lv.occlusion >= 0.0);
    CHECK(lv.occlusion <= 1.0);
  }
  // The fit is the least-squares line through the scenes' points (eval/statistics.hpp), and the
  // level means are the means of their scenes' points.
  const clutterest::LinearFit f = clutterest::least_squares_line(r.occlusion, r.diff_mm);
  CHECK((std::isnan(f.slope) ? std::isnan(r.slope.mean) : r.slope.mean == Approx(f.slope)));
  for (int l = 0; l < 2; ++l) {
    double occ = 0.0;
    for (std::size_t i = 0; i < r.occlusion.size(); ++i)
      if (r.level_of[i] == l) occ += r.occlusion[i];
    CHECK(r.levels[static_cast<std::size_t>(l)].occlusion == Approx(occ / 2.0));
  }
  CHECK_THAT(dose_markdown(r), Catch::Contains("| corner | 2 |"));

  Protocol p;
  p.name = "dose";
  p.seed = s.seed;
  p.parts = {{"easy", 2}, {"corner", 2}};
  p.methods = {"baseline", "random", "guided"};
  p.budgets = {2};
  p.primary = {"guided", "random", {"pooled"}};
  p.primary_k = 2;
  p.dose = Protocol::Dose{"guided", "random", 2, {"easy", "corner"}};
  p.validate();
  const Confirmation c = confirmation_report(d, p);
  CHECK_THAT(c.markdown, Catch::Contains("dose-response: the slope of guided - random at k = 2"));
  CHECK_THAT(c.markdown, Catch::Contains("### Dose-response"));
  CHECK_FALSE(c.markdown.find("on hard scenes at") != std::string::npos);  // no best: no best targets
  CHECK(c.report["dose"]["diff_mm"].size() == 4);
  Protocol bad = p;
  bad.dose->levels = {"easy", "hard"};
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("dose level 'hard' is not a part"));
  bad = p;
  bad.dose->k = 3;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("dose k"));
  bad = p;
  bad.best = "guided";
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("best and reference go together"));
}
