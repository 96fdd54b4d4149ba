#pragma once
// The fitness check of ObjectMemory (explore/object_memory.hpp): its settings and the judged
// alignment of a view with a track (docs/memory.md).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/geometry/registration.hpp"

namespace clutterest {

// ---- the fitness check -----------------------------------------------------------------------

/// The fitness check. The registration gives T (view -> the track's cloud at its last pose); the
/// object's motion since then is M = T^-1. Each point v of the (downsampled) view, mapped back to
/// T * v, is
///   an inlier        when a point of the track's cloud lies within inlier_distance;
///   new              otherwise, when the track's last frame did not see that place (occluded,
///                    e.g. a wall facing away or a part under a neighbour, or unknown): surface
///                    the memory has not seen, neither evidence for nor against;
///   contradicting    otherwise, when the last frame saw through that place (free space);
///   an outlier       otherwise (the last frame saw a surface there that the track lacks).
/// The expected points are the non-new ones. The alignment is accepted when all hold:
///   converged                 the registration says so;
///   inlier_fraction >= min    inliers / expected points;
///   overlap >= min_overlap    inliers / all view points (enough shared surface to judge);
///   inlier_rmse <= max        RMSE of the inliers;
///   seen_before <= max        contradicting / all view points (the view claims surface where
///                             the track's last frame saw free space: another, larger object);
///   seen_now <= max           share of the moved track cloud M * cloud that the current frame
///                             sees through (the track claims surface where the camera now sees
///                             free space: another, smaller object);
///   tilt <= max_tilt          pushes slide objects upright; a toppled object starts a new track;
///   |lift| <= max_lift        vertical displacement of the last view's centroid (objects stay
///                             on the table);
///   translation <= max        displacement of the last view's centroid.
/// Alignments are ranked by score = 1 - cost - seen_before - seen_now - rotation_prior * angle / pi,
/// cost = (sum over inliers of d^2 / r^2 + outliers + contradicting) / expected points (a
/// truncated quadratic that does not charge new surface); the small rotation prior breaks the
/// ties of symmetric objects in favour of the smaller turn (pushes translate more than they turn).
struct FitnessCheckSettings {
  float inlier_distance = 0.005f;      ///< r, m
  float visibility_tolerance = 0.01f;  ///< depth tolerance of the visibility tests, m
  float min_inlier_fraction = 0.6f;
  float min_overlap = 0.25f;
  float max_inlier_rmse = 0.003f;  ///< m
  float max_seen_before = 0.05f;
  float max_seen_now = 0.05f;
  float max_tilt = 0.5f;          ///< rad
  float max_lift = 0.015f;        ///< m
  float max_translation = 0.35f;  ///< m
  float rotation_prior = 0.1f;

  void validate() const {
    CLUTTEREST_CHECK(
        inlier_distance > 0.0f && visibility_tolerance > 0.0f && max_inlier_rmse > 0.0f && max_translation > 0.0f,
        "FitnessCheckSettings: distances must be positive");
    for (float f : {min_inlier_fraction, min_overlap, max_seen_before, max_seen_now})
      CLUTTEREST_CHECK(f >= 0.0f && f <= 1.0f, "FitnessCheckSettings: fractions must be in [0, 1]");
    CLUTTEREST_CHECK(max_tilt >= 0.0f && max_lift >= 0.0f && rotation_prior >= 0.0f,
                     "FitnessCheckSettings: max_tilt, max_lift and rotation_prior must be >= 0");
  }
};

/// The screening check of pass 2 (ObjectMemorySettings::screening): judges a coarse alignment,
/// so it is looser than the acceptance check everywhere (a necessary condition, not a verdict):
/// wider inliers, half the inlier fraction and overlap, no RMSE bound, three times the
/// visibility shares, wider motion limits.
inline FitnessCheckSettings loose_fitness() {
  FitnessCheckSettings f;
  f.inlier_distance = 0.008f;
  f.min_inlier_fraction = 0.3f;
  f.min_overlap = 0.12f;
  f.max_inlier_rmse = 0.008f;
  f.max_seen_before = 0.15f;
  f.max_seen_now = 0.15f;
  f.max_tilt = 0.6f;
  f.max_lift = 0.025f;
  f.max_translation = 0.4f;
  return f;
}

/// One judged alignment of a view with a track.
struct AlignmentCheck {
  bool accepted = false;
  std::string reason;              ///< the first failed criterion; empty when accepted
  Pose motion = Pose::Identity();  ///< world-frame motion since the track's last observation
  int hypothesis = -1;             ///< -1: identity guess (pass 1); k: yaw_hypotheses[k]
  bool unmoved = false;            ///< kept at the identity without a registration
  bool converged = false;
  double registration_fitness = std::numeric_limits<double>::infinity();  ///< backend's score
  Eigen::Index points = 0;                                                ///< view points judged
  Eigen::Index inliers = 0;
  Eigen::Index fresh = 0;                                      ///< new surface (not seen by the track's last frame)
  float inlier_fraction = 0.0f;                                ///< inliers / expected (= points - fresh)
  float overlap = 0.0f;                                        ///< inliers / points
  float inlier_rmse = std::numeric_limits<float>::infinity();  ///< m
  float cost = 1.0f;                                           ///< truncated quadratic over the expected points
  float seen_before = 1.0f;
  float seen_now = 1.0f;
  float rotation = 0.0f;     ///< rad, angle of the motion's rotation
  float tilt = 0.0f;         ///< rad
  float lift = 0.0f;         ///< m
  float translation = 0.0f;  ///< m

  /// Ranking of alignments (higher is better), see FitnessCheckSettings.
  float score(float rotation_prior) const {
    return 1.0f - cost - seen_before - seen_now - rotation_prior * rotation / 3.14159265f;
  }
};

}  // namespace clutterest
