#pragma once
// ObjectMemory's records (explore/object_memory.hpp): a tracked object, what one update did with
// each view, and the memory's settings.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/explore/fitness_check.hpp"
#include "clutterest/explore/partial_views.hpp"
#include "clutterest/geometry/voxel_filter.hpp"
#include "clutterest/uncertainty/map.hpp"
#include "clutterest/uncertainty/memory_map.hpp"

namespace clutterest {

// ---- tracks ----------------------------------------------------------------------------------

/// One tracked object.
struct Track {
  int id = -1;
  Pose pose = Pose::Identity();                  ///< object frame -> world, at the last observation
  WeightedCloud model;                           ///< accumulated cloud, object frame (bounded voxel filter)
  float voxel = 0.0f;                            ///< voxel size of the last filter (grows when the bound bites)
  Vec3 last_view_centroid = Vec3::Zero();        ///< world, centroid of the last view
  std::shared_ptr<const DepthFrame> last_frame;  ///< the frame of the last view
  Pose counted_pose = Pose::Identity();          ///< pose at the last view that counted as a new view
  int first_step = 0;
  int last_step = 0;
  int observations = 0;  ///< views merged

  /// The accumulated cloud at the track's pose (world frame).
  Cloud world_cloud() const { return transform(pose, model.points); }
  /// The accumulated cloud and its view counts, for MemoryMapBuilder.
  RememberedSurface remembered() const { return RememberedSurface{world_cloud(), model.views}; }
};

enum class AssociationKind {
  created,  ///< no track fitted: a new track
  kept,     ///< pass 1: mask overlap, identity guess
  moved,    ///< pass 2: centroid and yaw guesses
};

inline const char* to_string(AssociationKind k) {
  switch (k) {
    case AssociationKind::created:
      return "created";
    case AssociationKind::kept:
      return "kept";
    case AssociationKind::moved:
      return "moved";
  }
  return "unknown";
}

/// What update() did with one view.
struct ViewAssociation {
  int track = -1;  ///< track id the view now belongs to
  AssociationKind kind = AssociationKind::created;
  AlignmentCheck check;           ///< the accepted alignment (default for created)
  int candidates = 0;             ///< track candidates judged for this view (both passes)
  int rejected = 0;               ///< of which the fitness check rejected
  Eigen::Index model_points = 0;  ///< accumulated points after the merge
};

struct MemoryUpdate {
  std::vector<ViewAssociation> views;  ///< one per view, same order
  std::vector<int> lost;               ///< tracks not seen in this observation (kept)
  std::vector<int> forgotten;          ///< tracks dropped in this update
  int registrations = 0;               ///< align() calls at full resolution
  int screenings = 0;                  ///< pass 2: coarse align() calls (screening_voxel)
  int screened_out = 0;                ///< pass 2: guesses the screening check dropped
  int unmoved = 0;                     ///< views kept at the identity without a registration
};

/// The screening voxel the programs use with PCL's registration (ObjectMemorySettings).
inline constexpr float kScreeningVoxel = 0.006f;

struct ObjectMemorySettings {
  BoundedVoxelSettings accumulation;  ///< 3 mm voxels, at most 4096 points per object
  float registration_voxel = 0.003f;  ///< the view is downsampled to this for align(), m
  /// The track's cloud is downsampled to this for align() when it is accumulated finer (the
  /// fitness check still uses all of it); 0 = align to the whole cloud.
  float target_voxel = 0.003f;  ///< m
  /// A tight fit: accepted, inlier fraction >= tight_inlier_fraction and inlier RMSE <=
  /// tight_rmse. Pass 1 keeps a view that fits its track tightly at the identity without a
  /// registration (register only what moved); pass 2 stops trying yaw guesses at the first
  /// tight fit (the guesses come in order of the size of the turn). Negative: neither shortcut.
  float tight_rmse = 0.0015f;  ///< m
  float tight_inlier_fraction = 0.95f;
  MapGrid grid;                ///< top-down grid of the pass-1 masks
  float min_mask_iou = 0.3f;   ///< pass 1
  float gate_distance = 0.3f;  ///< pass 2, m (pushes are 15 cm)
  int max_candidates = 3;      ///< pass 2: nearest tracks tried per view
  std::vector<float> yaw_hypotheses = {0.0f,        0.5235988f, -0.5235988f, 1.0471976f,
                                       -1.0471976f, 1.5707964f, 3.1415927f};  ///< rad, pass 2
  FitnessCheckSettings fitness;
  /// Pass 2 screening: each yaw guess is first aligned with the view downsampled to
  /// screening_voxel (to the usual target) and the result judged by the loose `screening` check
  /// (against the whole track); only a guess that passes is registered at full resolution (from
  /// the guess, as without the screening). A guess whose coarse view has fewer than
  /// screening_min_points points, or whose coarse alignment fails, is registered unscreened.
  /// A guess whose coarse result lies within screening_same_translation / _rotation of that of
  /// a guess already accepted for the pair is not registered again (the same basin), and a
  /// full-resolution alignment that fails the loose check is not refined (refine_on_expected).
  /// 0 = off, the library default: whether a coarse alignment lands in the basin of the full
  /// one depends on the registration (the programs turn it on with PCL's chain and
  /// make_screening_registration(), kScreeningVoxel; a plain point-to-point ICP on a 6 mm view
  /// misses the best guess of tests/explore's symmetric box).
  float screening_voxel = 0.0f;  ///< m
  int screening_min_points = 60;
  FitnessCheckSettings screening = loose_fitness();
  float screening_same_translation = 0.003f;  ///< m, at the track's last view centroid
  float screening_same_rotation = 0.035f;     ///< rad (2 degrees)
  int max_lost_steps = 5;                     ///< unseen for more observations than this: forgotten
  int threads = 1;                            ///< registrations in parallel (0 = all cores)
  /// Align a second time with the view's expected part only (the new surface removed).
  bool refine_on_expected = true;
  /// A view counts as a new view (voxel view counts + 1) only when the object moved at least
  /// this much relative to the camera since the last counted view: the same view again adds
  /// points to the average but no new evidence.
  float distinct_view_translation = 0.01f;  ///< m
  float distinct_view_rotation = 0.0873f;   ///< rad (5 degrees)

  void validate() const {
    accumulation.validate();
    fitness.validate();
    grid.validate();
    CLUTTEREST_CHECK(registration_voxel > 0.0f && std::isfinite(registration_voxel),
                     "ObjectMemorySettings: registration_voxel must be positive");
    CLUTTEREST_CHECK(target_voxel >= 0.0f && std::isfinite(target_voxel),
                     "ObjectMemorySettings: target_voxel must be >= 0 (0 = off)");
    CLUTTEREST_CHECK(std::isfinite(tight_rmse) && tight_inlier_fraction >= 0.0f && tight_inlier_fraction <= 1.0f,
                     "ObjectMemorySettings: tight_rmse must be finite, tight_inlier_fraction in [0, 1]");
    CLUTTEREST_CHECK(min_mask_iou > 0.0f && min_mask_iou <= 1.0f,
                     "ObjectMemorySettings: min_mask_iou must be in (0, 1]");
    CLUTTEREST_CHECK(gate_distance >= 0.0f && max_candidates >= 0 && max_lost_steps >= 0,
                     "ObjectMemorySettings: gate_distance, max_candidates, max_lost_steps must be >= 0");
    screening.validate();
    CLUTTEREST_CHECK(screening_voxel >= 0.0f && std::isfinite(screening_voxel) && screening_min_points >= 3 &&
                         screening_same_translation >= 0.0f && screening_same_rotation >= 0.0f,
                     "ObjectMemorySettings: screening_voxel and the screening tolerances must be >= 0 (0 = off), "
                     "screening_min_points >= 3");
    for (float y : yaw_hypotheses)
      CLUTTEREST_CHECK(std::isfinite(y), "ObjectMemorySettings: yaw hypotheses must be finite");
  }
};

}  // namespace clutterest
