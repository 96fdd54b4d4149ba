#pragma once
// One scoring rule for every program (the paper's Sec. IV and Eq. (10); docs/reproduction.md,
// "Scoring"). Per step and true object:
//   - estimated: the symmetric Chamfer distance (geometry/chamfer.hpp) between its estimate,
//     resampled to `points` points, and `points` samples of its true surface where it lies now;
//   - missing (no estimate in this view: hidden, or too few pixels): the penalty
//       mean over its true surface of min(distance to the nearest estimated point of the whole
//       scene, missing_cap),
//     so a hidden object costs what it would cost if nothing were said about it, and revealing it
//     counts; it is never scored with a stale estimate at an old pose;
//   - off the table: its step-0 score, never better.
// Every object on the table at step 0 is scored, visible or not (T of Eq. (10)). Beside the
// per-object mean: the scene Chamfer distance (all estimates against all true surfaces) and the
// oracle floor (two independent samplings of the same surface, the best any estimate can score).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/geometry/chamfer.hpp"
#include "clutterest/geometry/kdtree.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/geometry/sampling.hpp"

namespace clutterest {

struct ScoringSettings {
  Eigen::Index points = 16384;     ///< samples per true surface; estimates are resampled to it
  double missing_cap = 0.10;       ///< m: per-point cap of the missing-object penalty
  double better_tolerance = 1e-4;  ///< m: "better" = the CD dropped by more than this
  std::uint64_t seed = 0;          ///< object k's truth samples: derive_seed(seed, k)
  int threads = 1;                 ///< Chamfer threads (the result does not depend on it)

  void validate() const {
    CLUTTEREST_CHECK(points >= 1, "ScoringSettings::points must be >= 1");
    CLUTTEREST_CHECK(missing_cap > 0 && std::isfinite(missing_cap), "ScoringSettings::missing_cap must be positive");
    CLUTTEREST_CHECK(better_tolerance >= 0 && std::isfinite(better_tolerance),
                     "ScoringSettings::better_tolerance must be >= 0");
  }
};

enum class ScoreState : std::uint8_t { estimated, missing, off_table };

inline const char* to_string(ScoreState s) {
  switch (s) {
    case ScoreState::estimated:
      return "estimated";
    case ScoreState::missing:
      return "missing";
    case ScoreState::off_table:
      return "off_table";
  }
  return "unknown";
}

struct ObjectScore {
  double cd = std::numeric_limits<double>::quiet_NaN();     ///< m, mean distance
  double cd_sq = std::numeric_limits<double>::quiet_NaN();  ///< m^2, mean squared distance
  ScoreState state = ScoreState::missing;
};

struct StepScore {
  std::vector<ObjectScore> objects;                            ///< one per true object
  double scene_cd = std::numeric_limits<double>::quiet_NaN();  ///< all estimates vs all truth
  double scene_cd_sq = std::numeric_limits<double>::quiet_NaN();
};

/// Exactly `n` columns of `c` (non-empty), seeded: a random subset when it has more, every point
/// once plus random repeats when it has fewer, `c` itself when it has n.
inline Cloud resample(const Cloud& c, Eigen::Index n, std::uint64_t seed) {
  CLUTTEREST_CHECK(c.cols() > 0, "resample: the cloud is empty");
  CLUTTEREST_CHECK(n >= 1, "resample: n must be >= 1");
  if (c.cols() == n) return c;
  Rng rng(seed);
  Cloud out(3, n);
  if (c.cols() > n) {  // partial Fisher-Yates over the indices
    std::vector<Eigen::Index> idx(static_cast<std::size_t>(c.cols()));
    std::iota(idx.begin(), idx.end(), Eigen::Index{0});
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto j = static_cast<std::size_t>(i) + rng.below(idx.size() - static_cast<std::size_t>(i));
      std::swap(idx[static_cast<std::size_t>(i)], idx[j]);
      out.col(i) = c.col(idx[static_cast<std::size_t>(i)]);
    }
    return out;
  }
  out.leftCols(c.cols()) = c;
  for (Eigen::Index i = c.cols(); i < n; ++i) {
    out.col(i) = c.col(static_cast<Eigen::Index>(rng.below(static_cast<std::size_t>(c.cols()))));
  }
  return out;
}

/// Mean (and mean squared) of min(distance to `scene`, cap) over `truth`: the penalty of a true
/// object that has no estimate. `scene` may be null (no estimate anywhere): every point costs cap.
inline ObjectScore missing_penalty(const Cloud& truth, const KdTree* scene, double cap, int threads = 1) {
  check_cloud(truth, "missing_penalty: truth");
  ObjectScore s;
  s.state = ScoreState::missing;
  if (!scene) {
    s.cd = cap;
    s.cd_sq = cap * cap;
    return s;
  }
  const Eigen::VectorXf d = nearest_distances(truth, *scene, threads);
  double sum = 0.0, sum_sq = 0.0;
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    const double v = std::min(static_cast<double>(d[i]), cap);
    sum += v;
    sum_sq += v * v;
  }
  s.cd = sum / static_cast<double>(d.size());
  s.cd_sq = sum_sq / static_cast<double>(d.size());
  return s;
}

/// The oracle floor of one surface: the Chamfer distance between two independent samplings of
/// `mesh` with `points` points each (what a perfect estimate scores under this metric).
inline ChamferResult oracle_floor(const TriangleMesh& mesh, Eigen::Index points, std::uint64_t seed, int threads = 1) {
  return chamfer_distance(sample_surface(mesh, points, derive_seed(seed, 0)),
                          sample_surface(mesh, points, derive_seed(seed, 1)), threads);
}

/// Scores the steps of one episode against the truth (see the file comment).
class SceneScorer {
 public:
  /// `meshes[k]`: true object k in its own frame.
  SceneScorer(const std::vector<TriangleMesh>& meshes, const ScoringSettings& settings = {}) : settings_(settings) {
    settings_.validate();
    CLUTTEREST_CHECK(!meshes.empty(), "SceneScorer: no true objects");
    for (std::size_t k = 0; k < meshes.size(); ++k) {
      check_mesh(meshes[k], "SceneScorer: mesh " + std::to_string(k));
      truth_local_.push_back(
          sample_surface(meshes[k], settings_.points, derive_seed(settings_.seed, static_cast<std::uint64_t>(k))));
    }
  }

  std::size_t num_objects() const { return truth_local_.size(); }
  const ScoringSettings& settings() const { return settings_; }
  const Cloud& truth_local(std::size_t k) const { return truth_local_.at(k); }

  /// One step. `estimates[k]`: object k's estimated points in the world frame (nullptr or empty:
  /// no estimate), `poses[k]` where it lies, `off_table[k]` whether it has left the table;
  /// `step0`: the episode's first step score (required once an object is off the table; the
  /// first step itself passes nullptr, and an object off the table there counts as missing).
  /// `unmatched`: estimates of the view that belong to no true object (a segment no object's mask
  /// matches): points of the scene's estimate, so they count in the missing-object penalty and the
  /// scene Chamfer distance, but they are no object's estimate.
  StepScore score(const std::vector<const Cloud*>& estimates, const std::vector<Pose>& poses,
                  const std::vector<std::uint8_t>& off_table, const StepScore* step0 = nullptr,
                  const std::vector<const Cloud*>& unmatched = {}) const {
    const std::size_t n = truth_local_.size();
    CLUTTEREST_CHECK(
        estimates.size() == n && poses.size() == n && off_table.size() == n,
        "SceneScorer::score: need one estimate slot, pose and off-table flag per object (" + std::to_string(n) + ")");
    CLUTTEREST_CHECK(!step0 || step0->objects.size() == n, "SceneScorer::score: step0 has the wrong size");
    std::vector<Cloud> est(n), truth(n);
    Eigen::Index est_total = 0, truth_total = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (estimates[k] && estimates[k]->cols() > 0) {
        check_cloud(*estimates[k], "SceneScorer::score: estimate " + std::to_string(k));
        est[k] = resample(*estimates[k], settings_.points, derive_seed(settings_.seed ^ 0xe57ull, k));
        est_total += est[k].cols();
      }
      if (!off_table[k]) {
        CLUTTEREST_CHECK(poses[k].matrix().allFinite(),
                         "SceneScorer::score: pose " + std::to_string(k) + " is not finite");
        truth[k] = transform(poses[k], truth_local_[k]);
        truth_total += truth[k].cols();
      }
    }
    std::vector<Cloud> extra;
    for (std::size_t i = 0; i < unmatched.size(); ++i) {
      if (!unmatched[i] || unmatched[i]->cols() == 0) continue;
      check_cloud(*unmatched[i], "SceneScorer::score: unmatched estimate " + std::to_string(i));
      extra.push_back(resample(*unmatched[i], settings_.points, derive_seed(settings_.seed ^ 0xa11ull, i)));
    }
    const Cloud all_est = concat(est, est_total, extra);
    std::unique_ptr<KdTree> scene_tree;
    if (all_est.cols() > 0) scene_tree = std::make_unique<KdTree>(all_est);

    StepScore out;
    out.objects.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      ObjectScore& o = out.objects[k];
      if (off_table[k] && step0) {
        o = step0->objects[k];
        o.state = ScoreState::off_table;
      } else if (off_table[k]) {
        o.state = ScoreState::off_table;  // gone before the first view: no value at all
      } else if (est[k].cols() > 0) {
        const ChamferResult c = chamfer_distance(est[k], truth[k], settings_.threads);
        o.cd = c.mean;
        o.cd_sq = c.mean_squared;
        o.state = ScoreState::estimated;
      } else {
        o = missing_penalty(truth[k], scene_tree.get(), settings_.missing_cap, settings_.threads);
      }
    }
    const Cloud all_truth = concat(truth, truth_total);
    if (all_est.cols() > 0 && all_truth.cols() > 0) {
      const ChamferResult c = chamfer_distance(all_est, all_truth, settings_.threads);
      out.scene_cd = c.mean;
      out.scene_cd_sq = c.mean_squared;
    }
    return out;
  }

 private:
  /// `parts` (total columns) followed by `more`, side by side.
  static Cloud concat(const std::vector<Cloud>& parts, Eigen::Index total, const std::vector<Cloud>& more = {}) {
    for (const Cloud& p : more) total += p.cols();
    Cloud all(3, total);
    Eigen::Index at = 0;
    for (const std::vector<Cloud>* list : {&parts, &more}) {
      for (const Cloud& p : *list) {
        all.middleCols(at, p.cols()) = p;
        at += p.cols();
      }
    }
    return all;
  }

  ScoringSettings settings_;
  std::vector<Cloud> truth_local_;
};

/// Eq. (10) with a tolerance: the share of the T objects whose CD dropped by more than
/// `tolerance` (NaN values count as not better; T = before.size(), every scored object).
inline double better_rate(const std::vector<double>& before, const std::vector<double>& after, double tolerance) {
  CLUTTEREST_CHECK(before.size() == after.size() && !before.empty(),
                   "better_rate: need the same, non-zero number of objects before and after");
  CLUTTEREST_CHECK(tolerance >= 0 && std::isfinite(tolerance), "better_rate: tolerance must be >= 0");
  std::size_t better = 0;
  for (std::size_t i = 0; i < before.size(); ++i) better += after[i] < before[i] - tolerance;
  return static_cast<double>(better) / static_cast<double>(before.size());
}

}  // namespace clutterest
