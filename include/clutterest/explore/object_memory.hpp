#pragma once
// ObjectMemory: keeps every object's identity through the interactions and fuses its views
// (docs/memory.md). Neither the paper nor HyperPCR remembers; this is what lets a side seen before
// a push still count after it.
//
// Per observation, update(views, obs, step) takes one partial cloud per object (world frame; the
// observation's mask ids are NOT used: they need not be stable) and the observation (its depth
// image and camera, for the visibility tests of the fitness check):
//  1. Association, pass 1 (objects that stayed): every track's accumulated cloud at its last
//     pose is projected top-down (predicted mask) and compared with each view's projection
//     (observed mask); pairs with IoU >= min_mask_iou, best first, are kept at the identity
//     when they fit tightly there (unmoved: no registration), else registered from the
//     identity guess, and kept when the fitness check accepts.
//  2. Association, pass 2 (objects that moved): each remaining view is tried against the
//     max_candidates nearest remaining tracks (x-y distance of the view's centroid to the
//     track's last view centroid <= gate_distance), from the guesses "centroid onto centroid,
//     then a yaw of theta about it", theta in yaw_hypotheses; each guess is screened first (a
//     coarse alignment at screening_voxel and a loose check), only the plausible ones are
//     registered at full resolution; per pair the best-scoring alignment is judged, and the
//     accepted pairs are assigned greedily, highest score first.
//  3. Each matched track's pose becomes motion * pose and the view is merged into its
//     accumulated cloud (object frame, bounded voxel filter: 3 mm, at most 4096 points). The
//     views left start new tracks (frame: object_frame of the view). Tracks not seen are kept
//     for max_lost_steps observations (they may reappear), then forgotten.
//
// The registration (source = the view, voxel-downsampled; target = the track's accumulated cloud
// at its last pose, downsampled to target_voxel when it is accumulated finer) comes from a
// `Registration` policy; the fitness check is ours and does not trust the backend's score
// (FitnessCheckSettings).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/parallel.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/explore/fitness_check.hpp"
#include "clutterest/explore/partial_views.hpp"
#include "clutterest/explore/track.hpp"
#include "clutterest/explore/world.hpp"
#include "clutterest/geometry/kdtree.hpp"
#include "clutterest/geometry/object_frame.hpp"
#include "clutterest/geometry/registration.hpp"
#include "clutterest/geometry/voxel_filter.hpp"
#include "clutterest/uncertainty/map.hpp"
#include "clutterest/uncertainty/memory_map.hpp"

namespace clutterest {

template <Registration Reg>
class ObjectMemory {
 public:
  using Settings = ObjectMemorySettings;
  Settings settings;
  Reg registration;
  Reg screening;  ///< pass 2's coarse alignments (a copy of `registration` unless given)

  ObjectMemory() = default;
  explicit ObjectMemory(Reg r, Settings s = Settings())
      : settings(std::move(s)), registration(r), screening(std::move(r)) {}
  ObjectMemory(Reg r, Reg screen, Settings s)
      : settings(std::move(s)), registration(std::move(r)), screening(std::move(screen)) {}

  /// Tracks alive (seen within max_lost_steps): older tracks first, new ones appended.
  const std::vector<Track>& tracks() const { return tracks_; }
  /// The track with this id, or nullptr.
  const Track* find(int id) const {
    for (const Track& t : tracks_)
      if (t.id == id) return &t;
    return nullptr;
  }
  const Track& track(int id) const {
    const Track* t = find(id);
    CLUTTEREST_CHECK(t != nullptr, "ObjectMemory: no track with id " + std::to_string(id));
    return *t;
  }
  void clear() {
    tracks_.clear();
    next_id_ = 0;
    last_step_ = std::numeric_limits<int>::min();
  }

  /// Judges the alignment of `view` (world) of observation `obs` with track `t`, from the
  /// guesses of one pass (all_hypotheses = false: identity; true: yaw_hypotheses); returns the
  /// best-scoring one with its verdict.
  AlignmentCheck judge(const Track& t, const Cloud& view, const Observation& obs, bool all_hypotheses) const {
    settings.validate();
    check_cloud(view, "ObjectMemory::judge: view");
    const DepthFrame now(obs.depth, obs.camera);
    const Prepared p = prepare(t);
    Counts counts;
    const Cloud screen = settings.screening_voxel > 0.0f ? voxel_downsample(view, settings.screening_voxel) : Cloud();
    return judge_prepared(p, t, voxel_downsample(view, settings.registration_voxel), screen, view.rowwise().mean(), now,
                          all_hypotheses, counts);
  }

  /// One observation (file comment). views[k]: object k's partial cloud of `obs` (world frame).
  /// Steps must increase from one update to the next.
  MemoryUpdate update(const std::vector<Cloud>& views, const Observation& obs, int step) {
    settings.validate();
    for (std::size_t k = 0; k < views.size(); ++k)
      check_cloud(views[k], "ObjectMemory::update: view " + std::to_string(k));
    CLUTTEREST_CHECK(step > last_step_, "ObjectMemory::update: step " + std::to_string(step) +
                                            " does not follow the previous update's step " +
                                            std::to_string(last_step_));
    const auto frame = std::make_shared<const DepthFrame>(obs.depth, obs.camera);
    last_step_ = step;

    const std::size_t nv = views.size(), nt = tracks_.size();
    std::vector<Cloud> source(nv);
    std::vector<Vec3> centroid(nv);
    std::vector<std::vector<int>> view_px(nv);
    for (std::size_t k = 0; k < nv; ++k) {
      source[k] = voxel_downsample(views[k], settings.registration_voxel);
      centroid[k] = views[k].rowwise().mean();
      view_px[k] = footprint_pixels(views[k], settings.grid);
    }
    std::vector<Prepared> prepared;
    prepared.reserve(nt);
    for (const Track& t : tracks_) prepared.push_back(prepare(t));

    MemoryUpdate out;
    out.views.resize(nv);
    std::vector<int> track_of(nv, -1);  // index into tracks_
    std::vector<int> view_of(nt, -1);
    std::vector<AlignmentCheck> accepted(nv);
    const float prior = settings.fitness.rotation_prior;

    std::vector<Cloud> screen(nv);  // pass 2's coarse views (screening_voxel)
    // Judges (track, view) pairs in parallel; results in list order.
    auto judge_all = [&](const std::vector<std::pair<std::size_t, std::size_t>>& pairs, bool all) {
      std::vector<AlignmentCheck> res(pairs.size());
      std::vector<Counts> counts(pairs.size());
      parallel_for(pairs.size(), settings.threads, [&](std::size_t i) {
        const auto [t, v] = pairs[i];
        res[i] = judge_prepared(prepared[t], tracks_[t], source[v], screen[v], centroid[v], *frame, all, counts[i]);
      });
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        out.registrations += counts[i].registrations;
        out.screenings += counts[i].screenings;
        out.screened_out += counts[i].screened_out;
        ViewAssociation& a = out.views[pairs[i].second];
        ++a.candidates;
        if (!res[i].accepted) ++a.rejected;
      }
      return res;
    };

    // Pass 1: predicted vs observed masks, identity guess.
    {
      std::vector<std::tuple<float, std::size_t, std::size_t>> ranked;
      for (std::size_t t = 0; t < nt; ++t)
        for (std::size_t v = 0; v < nv; ++v) {
          const float iou = pixel_iou(prepared[t].footprint, view_px[v]);
          if (iou >= settings.min_mask_iou) ranked.emplace_back(-iou, t, v);
        }
      std::sort(ranked.begin(), ranked.end());
      std::vector<std::pair<std::size_t, std::size_t>> pairs;
      for (const auto& r : ranked) pairs.emplace_back(std::get<1>(r), std::get<2>(r));
      const std::vector<AlignmentCheck> res = judge_all(pairs, false);
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        const auto [t, v] = pairs[i];
        if (!res[i].accepted || view_of[t] >= 0 || track_of[v] >= 0) continue;
        view_of[t] = static_cast<int>(v), track_of[v] = static_cast<int>(t);
        accepted[v] = res[i];
        out.views[v].kind = AssociationKind::kept;
      }
    }

    // Pass 2: nearest remaining tracks, centroid and yaw guesses.
    {
      std::vector<std::pair<std::size_t, std::size_t>> pairs;
      for (std::size_t v = 0; v < nv; ++v) {
        if (track_of[v] >= 0) continue;
        std::vector<std::pair<float, std::size_t>> near;
        for (std::size_t t = 0; t < nt; ++t) {
          if (view_of[t] >= 0) continue;
          const float d = (tracks_[t].last_view_centroid.head<2>() - centroid[v].head<2>()).norm();
          if (d <= settings.gate_distance) near.emplace_back(d, t);
        }
        std::sort(near.begin(), near.end());
        if (near.size() > static_cast<std::size_t>(settings.max_candidates))
          near.resize(static_cast<std::size_t>(settings.max_candidates));
        for (const auto& n : near) pairs.emplace_back(n.second, v);
        if (!near.empty() && settings.screening_voxel > 0.0f)
          screen[v] = voxel_downsample(views[v], settings.screening_voxel);
      }
      const std::vector<AlignmentCheck> res = judge_all(pairs, true);
      std::vector<std::tuple<float, std::size_t, std::size_t, std::size_t>> ranked;
      for (std::size_t i = 0; i < pairs.size(); ++i)
        if (res[i].accepted) ranked.emplace_back(-res[i].score(prior), pairs[i].first, pairs[i].second, i);
      std::sort(ranked.begin(), ranked.end());
      for (const auto& [neg, t, v, i] : ranked) {
        if (view_of[t] >= 0 || track_of[v] >= 0) continue;
        view_of[t] = static_cast<int>(v), track_of[v] = static_cast<int>(t);
        accepted[v] = res[i];
        out.views[v].kind = AssociationKind::moved;
      }
    }

    // Merge the matched views; new tracks for the others; then the lost and the forgotten.
    for (std::size_t v = 0; v < nv; ++v) {
      if (track_of[v] < 0) continue;
      Track& t = tracks_[static_cast<std::size_t>(track_of[v])];
      t.pose = accepted[v].motion * t.pose;
      integrate(t, views[v], centroid[v], frame, step);
      out.views[v].track = t.id;
      out.views[v].check = accepted[v];
      out.views[v].model_points = t.model.size();
      out.unmoved += accepted[v].unmoved;
    }
    std::vector<Track> created;
    for (std::size_t v = 0; v < nv; ++v) {
      if (track_of[v] >= 0) continue;
      Track t;
      t.id = next_id_++;
      t.pose = object_frame(views[v]).to_world();
      t.first_step = step;
      integrate(t, views[v], centroid[v], frame, step);
      out.views[v].track = t.id;
      out.views[v].kind = AssociationKind::created;
      out.views[v].model_points = t.model.size();
      created.push_back(std::move(t));
    }
    std::vector<Track> alive;
    for (std::size_t t = 0; t < nt; ++t) {
      if (view_of[t] < 0) {
        if (step - tracks_[t].last_step > settings.max_lost_steps) {
          out.forgotten.push_back(tracks_[t].id);
          continue;
        }
        out.lost.push_back(tracks_[t].id);
      }
      alive.push_back(std::move(tracks_[t]));
    }
    for (Track& t : created) alive.push_back(std::move(t));
    tracks_ = std::move(alive);
    return out;
  }

 private:
  struct Prepared {
    Cloud world;   // accumulated cloud at the last pose
    Cloud coarse;  // `world` downsampled to target_voxel (empty: not needed)
    const Cloud& target() const { return coarse.cols() > 0 ? coarse : world; }  // what align() sees
    std::optional<KdTree> tree;                                                 // over `world`
    std::vector<int> footprint;                                                 // predicted mask
  };

  struct Counts {
    int registrations = 0, screenings = 0, screened_out = 0;
  };

  std::vector<Track> tracks_;
  int next_id_ = 0;
  int last_step_ = std::numeric_limits<int>::min();

  Prepared prepare(const Track& t) const {
    Prepared p;
    p.world = t.world_cloud();
    check_cloud(p.world, "ObjectMemory: track " + std::to_string(t.id) + " cloud");
    CLUTTEREST_CHECK(t.last_frame != nullptr, "ObjectMemory: track " + std::to_string(t.id) + " has no frame");
    p.tree.emplace(p.world);
    if (settings.target_voxel > settings.accumulation.voxel && p.world.cols() > 0)
      p.coarse = voxel_downsample(p.world, settings.target_voxel);
    p.footprint = footprint_pixels(p.world, settings.grid);
    return p;
  }

  void integrate(Track& t, const Cloud& view, const Vec3& centroid, const std::shared_ptr<const DepthFrame>& frame,
                 int step) const {
    const Cloud local = transform(t.pose.inverse(Eigen::Isometry), view);
    const PoseError change = pose_error(t.pose, t.counted_pose, Vec3::Zero());  // at the object origin
    const bool distinct = t.observations == 0 || change.translation >= settings.distinct_view_translation ||
                          change.rotation >= settings.distinct_view_rotation;
    WeightedCloud add = WeightedCloud::from_view(local);
    if (!distinct) std::fill(add.views.begin(), add.views.end(), std::uint16_t{0});
    BoundedVoxelResult r = bounded_voxel_merge(t.model, add, settings.accumulation);
    for (auto& v : r.cloud.views) v = std::max<std::uint16_t>(v, 1);  // seen at least now
    if (distinct) t.counted_pose = t.pose;
    t.model = std::move(r.cloud);
    t.voxel = r.voxel;
    t.last_view_centroid = centroid;
    t.last_frame = frame;
    t.last_step = step;
    ++t.observations;
  }

  /// The points of `source` that are not new surface under `transform` (FitnessCheckSettings).
  Cloud expected_points(const Prepared& p, const Track& t, const Cloud& source, const Pose& transform) const {
    const FitnessCheckSettings& f = settings.fitness;
    const float r2 = f.inlier_distance * f.inlier_distance;
    Cloud out(3, source.cols());
    Eigen::Index n = 0;
    for (Eigen::Index i = 0; i < source.cols(); ++i) {
      const Vec3 q = transform * Vec3(source.col(i));
      bool keep = p.tree->nearest(q).squared_distance <= r2;
      if (!keep) {
        const Space vis = t.last_frame->visibility(q, f.visibility_tolerance);
        keep = vis == Space::surface || vis == Space::free;
      }
      if (keep) out.col(n++) = source.col(i);
    }
    out.conservativeResize(3, n);
    return out;
  }

  /// The fitness check `f` (settings.fitness, or settings.screening) of one registration result.
  AlignmentCheck check(const Prepared& p, const Track& t, const Cloud& source, const DepthFrame& now,
                       const RegistrationResult& r, const FitnessCheckSettings& f) const {
    AlignmentCheck c;
    c.converged = true;
    c.registration_fitness = r.fitness;
    c.motion = r.transform.inverse(Eigen::Isometry);
    const float r2 = f.inlier_distance * f.inlier_distance;
    double sum_sq = 0.0, cost = 0.0;
    Eigen::Index contradicting = 0;
    c.points = source.cols();
    for (Eigen::Index i = 0; i < source.cols(); ++i) {
      const Vec3 q = r.transform * Vec3(source.col(i));
      const Neighbor n = p.tree->nearest(q);
      if (n.squared_distance <= r2) {
        ++c.inliers;
        sum_sq += static_cast<double>(n.squared_distance);
        cost += static_cast<double>(n.squared_distance / r2);
        continue;
      }
      const Space vis = t.last_frame->visibility(q, f.visibility_tolerance);
      if (vis == Space::hidden || vis == Space::unknown) {
        ++c.fresh;
      } else {
        cost += 1.0;
        if (vis == Space::free) ++contradicting;
      }
    }
    const Eigen::Index expected = c.points - c.fresh;
    c.inlier_fraction = expected > 0 ? static_cast<float>(c.inliers) / static_cast<float>(expected) : 0.0f;
    c.overlap = static_cast<float>(c.inliers) / static_cast<float>(std::max<Eigen::Index>(c.points, 1));
    c.cost = expected > 0 ? static_cast<float>(cost / static_cast<double>(expected)) : 1.0f;
    if (c.inliers > 0) c.inlier_rmse = static_cast<float>(std::sqrt(sum_sq / static_cast<double>(c.inliers)));
    c.seen_before = static_cast<float>(contradicting) / static_cast<float>(std::max<Eigen::Index>(c.points, 1));
    c.seen_now = now.seen_through_fraction(transform(c.motion, p.world), f.visibility_tolerance);
    c.rotation = rotation_angle(c.motion);
    c.tilt = tilt_angle(c.motion);
    const Vec3 moved = c.motion * t.last_view_centroid - t.last_view_centroid;
    c.lift = moved.z();
    c.translation = moved.norm();
    auto fail = [&](const std::string& what, float value, float limit) {
      c.reason = what + " " + std::to_string(value) + " (limit " + std::to_string(limit) + ")";
    };
    if (c.inlier_fraction < f.min_inlier_fraction) {
      fail("inlier fraction", c.inlier_fraction, f.min_inlier_fraction);
    } else if (c.overlap < f.min_overlap) {
      fail("overlap", c.overlap, f.min_overlap);
    } else if (c.inlier_rmse > f.max_inlier_rmse) {
      fail("inlier RMSE (m)", c.inlier_rmse, f.max_inlier_rmse);
    } else if (c.seen_before > f.max_seen_before) {
      fail("view seen through by the track's last frame", c.seen_before, f.max_seen_before);
    } else if (c.seen_now > f.max_seen_now) {
      fail("track seen through by the current frame", c.seen_now, f.max_seen_now);
    } else if (c.tilt > f.max_tilt) {
      fail("tilt (rad)", c.tilt, f.max_tilt);
    } else if (std::abs(c.lift) > f.max_lift) {
      fail("lift (m)", c.lift, f.max_lift);
    } else if (c.translation > f.max_translation) {
      fail("translation (m)", c.translation, f.max_translation);
    } else {
      c.accepted = true;
    }
    return c;
  }

  /// The backend's align(); a backend's own input requirement (e.g. GICP's minimum number of
  /// neighbours, which a small or far-downsampled view can miss) makes that alignment fail
  /// (not converged) instead of ending the update.
  RegistrationResult try_align(const Cloud& source, const Cloud& target, const Pose& guess, bool screen = false) const {
    try {
      return screen ? screening.align(source, target, guess) : registration.align(source, target, guess);
    } catch (const Error&) {
      return RegistrationResult{};
    }
  }

  /// Screens a pass-2 guess (settings.screening_voxel): the coarse alignment from `guess`, or
  /// nullopt when the guess is to be registered without screening (coarse clouds too small,
  /// alignment failed); `plausible` says whether the loose check passed, `check` is its verdict.
  struct Screened {
    Pose transform = Pose::Identity();
    bool plausible = false;
    AlignmentCheck check;
  };
  std::optional<Screened> screen_guess(const Prepared& p, const Track& t, const Cloud& source, const Cloud& coarse,
                                       const DepthFrame& now, const Pose& guess, Counts& counts) const {
    const auto min_points = static_cast<Eigen::Index>(settings.screening_min_points);
    if (settings.screening_voxel <= 0.0f || coarse.cols() < min_points) return std::nullopt;
    const RegistrationResult r = try_align(coarse, p.target(), guess, true);  // the coarse view, the usual target
    ++counts.screenings;
    if (!r.converged || !r.transform.matrix().allFinite()) return std::nullopt;
    Screened s;
    s.transform = r.transform;
    s.check = check(p, t, source, now, r, settings.screening);  // the full-resolution view, the whole track
    s.plausible = s.check.accepted;
    s.check.accepted = false;  // a coarse alignment is never accepted as such
    s.check.reason = s.plausible ? "" : "screened out: " + s.check.reason;
    return s;
  }

  AlignmentCheck judge_prepared(const Prepared& p, const Track& t, const Cloud& source, const Cloud& coarse,
                                const Vec3& centroid, const DepthFrame& now, bool all, Counts& counts) const {
    const float prior = settings.fitness.rotation_prior;
    AlignmentCheck best;
    best.reason = "no registration converged";
    bool have = false;
    const int n = all ? static_cast<int>(settings.yaw_hypotheses.size()) : 1;
    auto tight = [&](const AlignmentCheck& c) {
      return settings.tight_rmse >= 0.0f && c.accepted && c.inlier_fraction >= settings.tight_inlier_fraction &&
             c.inlier_rmse <= settings.tight_rmse;
    };
    if (!all && settings.tight_rmse >= 0.0f) {  // register only what moved
      RegistrationResult id;
      id.converged = true;
      AlignmentCheck c = check(p, t, source, now, id, settings.fitness);
      if (tight(c)) {
        c.unmoved = true;
        return c;
      }
    }
    std::vector<Pose> kept;  // pass 2: the coarse results of the guesses accepted so far
    auto seen_basin = [&](const Pose& a) {
      for (const Pose& b : kept) {
        const PoseError e = pose_error(a, b, t.last_view_centroid);
        if (e.translation <= settings.screening_same_translation && e.rotation <= settings.screening_same_rotation)
          return true;
      }
      return false;
    };
    for (int h = 0; h < n; ++h) {
      Pose guess = Pose::Identity();  // T: view -> track cloud
      std::optional<Screened> s;
      if (all) {  // centroid onto the last view's centroid, then a yaw about it
        guess = Eigen::Translation3f(t.last_view_centroid) *
                Eigen::AngleAxisf(-settings.yaw_hypotheses[static_cast<std::size_t>(h)], Vec3::UnitZ()) *
                Eigen::Translation3f(-centroid);
        s = screen_guess(p, t, source, coarse, now, guess, counts);
        if (s && (!s->plausible || seen_basin(s->transform))) {
          ++counts.screened_out;
          if (!have) {
            best = s->check;
            best.hypothesis = h;
            have = true;
          }
          continue;
        }
        // Registered from the guess itself, not from the coarse result: the same alignment as
        // without the screening (a coarse result can sit in another basin).
      }
      RegistrationResult r = try_align(source, p.target(), guess);
      ++counts.registrations;
      if (!r.converged || !r.transform.matrix().allFinite()) continue;
      // Pass 2 with screening: a first alignment that fails even the loose check is not refined.
      const bool hopeless = s && !check(p, t, source, now, r, settings.screening).accepted;
      if (settings.refine_on_expected && !hopeless) {
        // New surface (not seen by the track's last frame) has no counterpart in the track's
        // cloud and drags the fit; align again from here with the expected part of the view only.
        const Cloud expected = expected_points(p, t, source, r.transform);
        if (expected.cols() >= 3 && expected.cols() < source.cols()) {
          const RegistrationResult again = try_align(expected, p.target(), r.transform);
          ++counts.registrations;
          if (again.converged && again.transform.matrix().allFinite()) r = again;
        }
      }
      AlignmentCheck c = check(p, t, source, now, r, settings.fitness);
      c.hypothesis = all ? h : -1;
      // Accepted beats rejected; then the higher score; ties keep the earlier hypothesis.
      if (s && c.accepted) kept.push_back(s->transform);
      if (!have || (c.accepted && !best.accepted) ||
          (c.accepted == best.accepted && c.score(prior) > best.score(prior))) {
        best = std::move(c);
        have = true;
      }
      if (tight(best)) break;  // later guesses turn more
    }
    return best;
  }
};

}  // namespace clutterest
