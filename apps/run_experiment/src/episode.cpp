// Episode scoring and the outcome of a recorded run cut by the prefix rule (episode.hpp).
#include "clutterest_experiment/episode.hpp"

#include <ctime>

template struct clutterest::MemoryExplorer<clutterest_app::AnyShape, clutterest_app::AnyScale, clutterest_app::Fusion,
                                           clutterest_app::Strategy, clutterest_app::Checker,
                                           clutterest_app::TrackingRegistration>;

namespace clutterest_experiment {

const char* to_string(ThresholdRule r) {
  switch (r) {
    case ThresholdRule::independent:
      return "independent";
    case ThresholdRule::sorted_prefix:
      return "sorted_prefix";
    case ThresholdRule::dependent:
      return "dependent";
  }
  return "unknown";
}

int true_object(const std::vector<std::vector<int>>* segments, std::size_t s, int instance, int num_objects) {
  int k = instance - 1;
  if (segments) {
    CLUTTEREST_CHECK(s < segments->size(), "true_object: no segment map for view " + std::to_string(s));
    const std::vector<int>& to = (*segments)[s];
    k = instance >= 0 && static_cast<std::size_t>(instance) < to.size() ? to[static_cast<std::size_t>(instance)] - 1
                                                                        : -1;
  }
  return k >= 0 && k < num_objects ? k : -1;
}

void score_steps(const clutterest::ExplorationResult& result, const clutterest::SceneScorer& scorer,
                 const std::vector<std::vector<Pose>>& poses, const std::vector<std::vector<std::uint8_t>>& off,
                 const std::vector<std::vector<double>>& visible, EpisodeRecord& rec,
                 const std::vector<std::vector<int>>* segments) {
  const std::size_t n = scorer.num_objects();
  CLUTTEREST_CHECK(poses.size() == result.steps.size() && off.size() == result.steps.size(),
                   "score_steps: need one truth snapshot per step (" + std::to_string(result.steps.size()) +
                       " steps, " + std::to_string(poses.size()) + " snapshots)");
  CLUTTEREST_CHECK(!segments || segments->size() == result.steps.size(),
                   "score_steps: need one segment map per step (" + std::to_string(result.steps.size()) + " steps, " +
                       std::to_string(segments ? segments->size() : 0) + " maps)");
  rec.evaluated.assign(n, 0);
  rec.visible_at_start.assign(n, 0);
  clutterest::StepScore first;
  for (std::size_t s = 0; s < result.steps.size(); ++s) {
    const clutterest::ExplorationStep& st = result.steps[s];
    CLUTTEREST_CHECK(poses[s].size() == n && off[s].size() == n, "score_steps: truth snapshot " + std::to_string(s) +
                                                                     " has " + std::to_string(poses[s].size()) +
                                                                     " objects, expected " + std::to_string(n));
    StepRecord& sr = rec.steps[s];
    sr.objects.assign(n, ObjectStep{});
    std::vector<const Cloud*> est(n, nullptr), unmatched;
    for (std::size_t e = 0; e < st.estimates.size(); ++e) {
      const clutterest::ObjectEstimate& oe = st.estimates[e];
      const Cloud* points = oe.shape.points.cols() > 0 ? &oe.shape.points : &oe.partial;
      const int k = true_object(segments, s, oe.instance, static_cast<int>(n));
      if (k < 0) {
        if (segments) unmatched.push_back(points);  // a segment without an object: scene points only
        continue;
      }
      est[static_cast<std::size_t>(k)] = points;
      sr.objects[static_cast<std::size_t>(k)].visible = true;
      sr.objects[static_cast<std::size_t>(k)].uncertainty = st.object_uncertainty[e];
      sr.fallbacks += oe.shape.fallback ? 1 : 0;
    }
    const clutterest::StepScore score = scorer.score(est, poses[s], off[s], s == 0 ? nullptr : &first, unmatched);
    sr.scene_cd = score.scene_cd;
    sr.scene_cd_sq = score.scene_cd_sq;
    for (std::size_t k = 0; k < n; ++k) {
      ObjectStep& o = sr.objects[k];
      o.off_table = off[s][k] != 0;
      o.state = score.objects[k].state;
      if (s < visible.size() && k < visible[s].size()) o.visible_fraction = visible[s][k];
      if (s == 0) {
        rec.evaluated[k] = o.off_table ? 0 : 1;
        rec.visible_at_start[k] = o.visible ? 1 : 0;
      }
      if (!rec.evaluated[k]) continue;
      o.cd = score.objects[k].cd;
      o.cd_sq = score.objects[k].cd_sq;
    }
    if (s == 0) first = score;
  }
}

Outcome outcome_at(const EpisodeRecord& rec, float threshold, int total) {
  Outcome o;
  o.stop = stop_step(rec, threshold, total);
  o.motions = o.stop;
  const StepRecord& first = rec.steps.front();
  const StepRecord& end = rec.steps[static_cast<std::size_t>(o.stop)];
  for (int j = 0; j < o.stop; ++j) o.executed += rec.steps[static_cast<std::size_t>(j)].status == "executed";
  for (int k = 0; k < rec.num_objects(); ++k) {
    if (!rec.evaluated[static_cast<std::size_t>(k)]) continue;
    const ObjectStep& b = first.objects[static_cast<std::size_t>(k)];
    const ObjectStep& a = end.objects[static_cast<std::size_t>(k)];
    o.objects.push_back(k);
    o.before.push_back(b.cd);
    o.after.push_back(a.cd);
    o.before_sq.push_back(b.cd_sq);
    o.after_sq.push_back(a.cd_sq);
    o.isolated.push_back(rec.isolated_cd.empty() ? std::numeric_limits<double>::quiet_NaN()
                                                 : rec.isolated_cd[static_cast<std::size_t>(k)]);
    o.floor.push_back(rec.floor_cd.empty() ? std::numeric_limits<double>::quiet_NaN()
                                           : rec.floor_cd[static_cast<std::size_t>(k)]);
    o.visible_start.push_back(rec.visible_at_start.empty() ? 1 : rec.visible_at_start[static_cast<std::size_t>(k)]);
    o.off_table += a.off_table;
  }
  return o;
}

}  // namespace clutterest_experiment
