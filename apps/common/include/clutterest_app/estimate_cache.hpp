#pragma once
// EstimateCache: an object whose partial cloud is bit-identical to one already estimated in this
// episode keeps that estimate instead of being re-estimated with a new seed.
//
// Why: the estimators draw random proposals, so
// re-estimating an object that nothing touched changes its Chamfer distance by sampling noise
// alone; about half of the untouched objects would then count as "better" (Eq. (10)) for every
// method, pushes or not. Reusing the estimate makes untouched objects score exactly the same, and
// it skips most of the estimation work after a push (a push moves a few objects). A moved or
// newly (un)occluded object has a different partial cloud and is estimated afresh.
//
// Exact and deterministic: the cache lives for one episode and its content depends only on that
// episode's history (never on threads or other episodes), so the prefix rule of episode.hpp still
// holds. Keys compare the whole cloud, not just its hash.

#include <cstdint>
#include <cstring>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <vector>

#include "clutterest/core/types.hpp"
#include "clutterest/estimate/estimate.hpp"

namespace clutterest_app {

class EstimateCache {
 public:
  struct Stats {
    std::size_t scale_hits = 0, scale_misses = 0, shape_hits = 0, shape_misses = 0;
  };

  std::optional<clutterest::ScaleEstimate> scale(const clutterest::Cloud& partial) {
    std::lock_guard<std::mutex> lock(mutex_);
    const Entry* e = find(partial);
    if (e && e->scale) {
      ++stats_.scale_hits;
      return e->scale;
    }
    ++stats_.scale_misses;
    return std::nullopt;
  }
  void put_scale(const clutterest::Cloud& partial, const clutterest::ScaleEstimate& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    entry(partial).scale = s;
  }

  std::optional<clutterest::ShapeEstimate> shape(const clutterest::Cloud& partial,
                                                 const clutterest::ScaleEstimate& scale) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (const Entry* e = find(partial)) {
      for (const auto& [s, shape] : e->shapes) {
        if (s.factors == scale.factors && s.uncertainty == scale.uncertainty) {
          ++stats_.shape_hits;
          return shape;
        }
      }
    }
    ++stats_.shape_misses;
    return std::nullopt;
  }
  void put_shape(const clutterest::Cloud& partial, const clutterest::ScaleEstimate& scale,
                 const clutterest::ShapeEstimate& shape) {
    std::lock_guard<std::mutex> lock(mutex_);
    entry(partial).shapes.emplace_back(scale, shape);
  }

  Stats stats() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return stats_;
  }

 private:
  struct Entry {
    clutterest::Cloud partial;
    std::optional<clutterest::ScaleEstimate> scale;
    std::vector<std::pair<clutterest::ScaleEstimate, clutterest::ShapeEstimate>> shapes;
  };

  static std::uint64_t hash(const clutterest::Cloud& c) {
    std::uint64_t h = 1469598103934665603ull ^ static_cast<std::uint64_t>(c.cols());
    const unsigned char* p = reinterpret_cast<const unsigned char*>(c.data());
    const std::size_t n = static_cast<std::size_t>(c.size()) * sizeof(float);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
  }
  static bool same(const clutterest::Cloud& a, const clutterest::Cloud& b) {
    return a.cols() == b.cols() &&
           std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(float)) == 0;
  }
  const Entry* find(const clutterest::Cloud& partial) const {
    const auto range = index_.equal_range(hash(partial));
    for (auto it = range.first; it != range.second; ++it)
      if (same(entries_[it->second].partial, partial)) return &entries_[it->second];
    return nullptr;
  }
  Entry& entry(const clutterest::Cloud& partial) {
    const std::uint64_t h = hash(partial);
    const auto range = index_.equal_range(h);
    for (auto it = range.first; it != range.second; ++it)
      if (same(entries_[it->second].partial, partial)) return entries_[it->second];
    index_.emplace(h, entries_.size());
    entries_.push_back(Entry{partial, std::nullopt, {}});
    return entries_.back();
  }

  mutable std::mutex mutex_;
  std::unordered_multimap<std::uint64_t, std::size_t> index_;
  std::vector<Entry> entries_;
  Stats stats_;
};

}  // namespace clutterest_app
