#pragma once
// MemoryExplorer: the InteractiveExplorer loop with memory across pushes (docs/memory.md).
//
// It is an InteractiveExplorer (same policies, same Settings, same records; choose() is the
// base's) plus an ObjectMemory driven by a Registration policy. With memory.enabled = false,
// run() IS InteractiveExplorer::run (the paper: every step re-estimates from the current view).
// With memory on, each step
//   1. extracts the per-object partial views (ascending mask id, as the base);
//   2. updates the memory (association, motion, accumulation; ObjectMemory::update): the
//      track ids become the step's `tracks` and carry the push counts;
//   3. estimates every object from its accumulated cloud (memory.accumulate) or from its
//      current view, with the base's per-object seeds;
//   4. builds the uncertainty map with the memory rule (memory.memory_map;
//      MemoryMapBuilder: a region seen in any view is seen) or the plain rule;
//   5. chooses and executes the push as the base does.
// Per-step tracking reports go to `tracking` when given.

#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "clutterest/explore/explorer.hpp"
#include "clutterest/explore/object_memory.hpp"
#include "clutterest/uncertainty/memory_map.hpp"

namespace clutterest {

/// The memory switch and its settings (a runner's `--memory on|off` sets `enabled`).
struct MemorySettings {
  bool enabled = true;     ///< off: the base loop, no tracking, no accumulation
  bool accumulate = true;  ///< estimate from the accumulated cloud (else the current view)
  bool memory_map = true;  ///< the memory uncertainty rule (else MapBuilder's unseen rule)
  ObjectMemorySettings tracking;
  float view_decay = 0.25f;  ///< MemoryMapBuilder::Settings::view_decay
  int max_views = 4;         ///< MemoryMapBuilder::Settings::max_views
};

template <ShapeEstimatorLike ShapeEst, ScaleEstimatorLike ScaleEst, UncertaintyFusion Fusion,
          InteractionStrategy Strategy, PushChecker Checker, Registration Reg>
struct MemoryExplorer : InteractiveExplorer<ShapeEst, ScaleEst, Fusion, Strategy, Checker> {
  using Base = InteractiveExplorer<ShapeEst, ScaleEst, Fusion, Strategy, Checker>;
  MemorySettings memory;
  Reg registration;
  std::optional<Reg> screening;  ///< ObjectMemory::screening (unset: a copy of `registration`)

  MemoryExplorer() = default;
  explicit MemoryExplorer(Reg r) : registration(std::move(r)) {}

  /// Steps 1-4 with memory for one observation (the memory is updated).
  ExplorationStep perceive_with_memory(const Observation& obs, int index, ObjectMemory<Reg>& mem,
                                       MemoryUpdate& update) const {
    const auto& s = this->settings;
    s.validate();  // as the base perception (Base::complete) does
    const std::vector<PartialView> views = partial_views(obs, s.min_object_points);
    update = mem.update(view_clouds(views), obs, index);
    ExplorationStep rec;
    rec.index = index;
    rec.estimates.resize(views.size());
    std::vector<RememberedSurface> remembered(views.size());
    for (std::size_t i = 0; i < views.size(); ++i) {
      const Track& t = mem.track(update.views[i].track);
      ObjectEstimate& e = rec.estimates[i];
      e.instance = views[i].instance;
      e.partial = memory.accumulate ? t.world_cloud() : views[i].points;
      if (memory.memory_map) remembered[i] = t.remembered();
      rec.tracks.push_back(t.id);
    }
    parallel_for(rec.estimates.size(), s.threads, [&](std::size_t i) {  // as Base::complete: one seed per track
      ObjectEstimate& e = rec.estimates[i];
      e.frame = object_frame(e.partial);
      this->complete_object(e, derive_seed(s.seed, static_cast<std::uint64_t>(rec.tracks[i])), obs);
    });
    MemoryMapBuilder builder;
    builder.settings.map = s.map;
    builder.settings.view_decay = memory.view_decay;
    builder.settings.max_views = memory.max_views;
    rec.heights = builder.heights(obs, rec.estimates, s.threads);
    rec.uncertainty = memory.memory_map ? builder.uncertainty(rec.estimates, rec.heights, remembered, s.threads)
                                        : MapBuilder{s.map}.uncertainty(rec.estimates, rec.heights, s.threads);
    rec.object_uncertainty = rec.uncertainty.object_means();
    rec.push_counts.assign(rec.estimates.size(), 0);
    return rec;
  }

  /// The loop (file comment). `tracking`, when given, receives one MemoryUpdate per step
  /// (nothing with memory off).
  template <World W, class OnStep = NoStepCallback>
  ExplorationResult run(W& world, OnStep&& on_step = {}, std::vector<MemoryUpdate>* tracking = nullptr) const {
    if (!memory.enabled) return Base::run(world, std::forward<OnStep>(on_step));
    ObjectMemory<Reg> mem(registration, screening ? *screening : registration, memory.tracking);
    return this->loop(
        world,
        [&](const Observation& obs, int step, const ExplorationStep*) {
          MemoryUpdate update;
          ExplorationStep rec = perceive_with_memory(obs, step, mem, update);
          if (tracking) tracking->push_back(std::move(update));
          return rec;
        },
        std::forward<OnStep>(on_step));
  }
};

}  // namespace clutterest
