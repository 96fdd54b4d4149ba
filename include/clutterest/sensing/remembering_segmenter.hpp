#pragma once
// RememberingSegmenter<Base>: a Segmenter (segmenter.hpp) that wraps any other (e.g.
// PclDepthSegmenter) and uses its own previous frame to repair and name the base's segments. A
// fixed camera sees most of a heap unchanged after a push; a pixel whose depth moved by less than
// `stable_depth` still shows the object it showed before ("stable"). Per frame:
//
//   1. anchors   a previous segment is present in a base segment when enough of its stable
//                pixels lie there (min_anchor_pixels and min_anchor_share of them); each previous
//                segment belongs to the base segment that holds most of them;
//   2. split     a base segment holding two or more previous segments (objects that touch after
//                the push, merged by the base) is split among them: every pixel goes to the
//                nearest stable pixel inside the segment (4-connected, breadth first), when the
//                parts meet at a depth step (min_step_share of their boundary's pixel pairs
//                differ by more than min_boundary_step); a smooth boundary means the earlier
//                split was the error, and the base's union stands;
//   3. restore   a previous segment whose stable pixels the base left as background (it dropped a
//                small or noisy segment) keeps them, when enough remain;
//   4. adopt     a base segment holding no previous one (the pushed object, moved) takes the id
//                of a previous segment that found no successor, nearest first, sizes within
//                part_size_ratio;
//   5. moved     a previous segment still without a successor (the pushed object, now touching
//                another and merged with it) takes the largest part of a one-anchor base segment
//                that lies outside its anchor's previous pixels, is of a similar size and came
//                closer to the camera (an object moved in; where the camera now sees farther, an
//                occluder left and the part is the anchor's own newly seen surface) and meets the
//                rest at a depth step, as in 2;
//   6. ids       every other base segment gets a new id; ids are kept across frames.
//
// The first frame, or a frame from another camera or of another size, is the base's segments
// (relabelled 1..N). Not thread-safe (it keeps the previous frame); one per camera stream.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/image.hpp"
#include "clutterest/sensing/observation.hpp"
#include "clutterest/sensing/segmenter.hpp"

namespace clutterest {

struct RememberingSegmenterSettings {
  float stable_depth = 0.006f;    ///< m: a pixel whose depth changed by at most this keeps its segment
  int min_anchor_pixels = 60;     ///< px: stable pixels that make a previous segment present
  float min_anchor_share = 0.2f;  ///< ... and the share of that segment's stable pixels they must be
  int min_part_pixels = 150;      ///< px: smallest part restored or split off a moved object
  float part_size_ratio = 2.5f;   ///< a part and the previous segment it continues differ at most this factor in size
  float max_move_px = 120.0f;     ///< px: farthest a segment's centroid moves between frames (adopt, moved)
  float min_closer_share = 0.6f;  ///< share of a moved part's pixels that must have come closer to the camera
  int boundary_px = 3;            ///< px: pixels this close to an anchor's previous pixels stay with it (moved)
  float min_boundary_step = 0.005f;  ///< m: a depth step between neighbour pixels that marks a boundary
  float min_step_share = 0.3f;       ///< share of a split's boundary pixel pairs that must be such steps
  // The repairs, each of which may be switched off (ablations): steps 2, 3, 5 of the header.
  bool split = true;
  bool restore = true;
  bool split_moved = true;

  /// Throws clutterest::Error naming the first bad field.
  void validate() const {
    CLUTTEREST_CHECK(std::isfinite(stable_depth) && stable_depth > 0.0f,
                     "RememberingSegmenterSettings: stable_depth must be a positive number of metres");
    CLUTTEREST_CHECK(min_anchor_pixels >= 1, "RememberingSegmenterSettings: min_anchor_pixels must be >= 1");
    CLUTTEREST_CHECK(min_anchor_share >= 0.0f && min_anchor_share <= 1.0f,
                     "RememberingSegmenterSettings: min_anchor_share must be in [0, 1]");
    CLUTTEREST_CHECK(min_part_pixels >= 1, "RememberingSegmenterSettings: min_part_pixels must be >= 1");
    CLUTTEREST_CHECK(std::isfinite(part_size_ratio) && part_size_ratio >= 1.0f,
                     "RememberingSegmenterSettings: part_size_ratio must be >= 1");
    CLUTTEREST_CHECK(std::isfinite(max_move_px) && max_move_px > 0.0f,
                     "RememberingSegmenterSettings: max_move_px must be positive");
    CLUTTEREST_CHECK(min_closer_share >= 0.0f && min_closer_share <= 1.0f,
                     "RememberingSegmenterSettings: min_closer_share must be in [0, 1]");
    CLUTTEREST_CHECK(std::isfinite(min_boundary_step) && min_boundary_step > 0.0f,
                     "RememberingSegmenterSettings: min_boundary_step must be a positive number of metres");
    CLUTTEREST_CHECK(min_step_share >= 0.0f && min_step_share <= 1.0f,
                     "RememberingSegmenterSettings: min_step_share must be in [0, 1]");
    CLUTTEREST_CHECK(boundary_px >= 0 && boundary_px <= 16,
                     "RememberingSegmenterSettings: boundary_px must be in [0, 16]");
  }
};

/// What the last frame's repairs were.
struct RememberingStats {
  int split = 0;     ///< base segments split among previous ones (step 2)
  int restored = 0;  ///< previous segments kept from the background (step 3)
  int adopted = 0;   ///< base segments that took a lost id (step 4)
  int moved = 0;     ///< parts split off for a moved object (step 5)
  int kept = 0;      ///< segments that kept a previous id (any step)
  int fresh = 0;     ///< segments with a new id (step 6)
};

template <Segmenter Base>
class RememberingSegmenter {
 public:
  using Settings = RememberingSegmenterSettings;

  explicit RememberingSegmenter(Base base = Base{}, Settings settings = {})
      : base_(std::move(base)), settings_(settings) {
    settings_.validate();
  }
  const Settings& settings() const { return settings_; }
  const RememberingStats& last() const { return stats_; }
  Base& base() { return base_; }
  /// Forgets the previous frame: the next one is a first frame.
  void reset() { prev_mask_ = {}, prev_depth_ = {}, next_id_ = 1; }

  InstanceMask operator()(const Observation& obs) {
    InstanceMask segments = base_(obs);
    CLUTTEREST_CHECK(segments.width == obs.depth.width && segments.height == obs.depth.height &&
                         segments.data.size() == obs.depth.data.size(),
                     "RememberingSegmenter: the base's mask is " + std::to_string(segments.width) + " x " +
                         std::to_string(segments.height) + ", the depth " + std::to_string(obs.depth.width) + " x " +
                         std::to_string(obs.depth.height));
    stats_ = {};
    const bool same_view = !prev_mask_.empty() && prev_mask_.width == segments.width &&
                           prev_mask_.height == segments.height && same_camera(prev_camera_, obs.camera);
    InstanceMask out = same_view && next_id_ < kMaxId - 1024 ? repair(segments, obs.depth) : first_frame(segments);
    prev_mask_ = out;
    prev_depth_ = obs.depth;
    prev_camera_ = obs.camera;
    return out;
  }

 private:
  static constexpr int kMaxId = 65535;
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

  struct Region {
    std::size_t pixels = 0;
    double u = 0.0, v = 0.0;  ///< centroid sums, then the centroid
    void add(int pu, int pv) { ++pixels, u += pu, v += pv; }
    void finish() {
      if (pixels) u /= static_cast<double>(pixels), v /= static_cast<double>(pixels);
    }
    double distance(const Region& o) const { return std::hypot(u - o.u, v - o.v); }
  };

  static bool same_camera(const Camera& a, const Camera& b) {
    const CameraIntrinsics &ka = a.intrinsics, &kb = b.intrinsics;
    return ka.width == kb.width && ka.height == kb.height && ka.fx == kb.fx && ka.fy == kb.fy && ka.cx == kb.cx &&
           ka.cy == kb.cy && a.camera_to_world.matrix() == b.camera_to_world.matrix();
  }

  InstanceMask first_frame(InstanceMask segments) {
    const int n = relabel_by_size(segments);
    stats_.fresh = n;
    next_id_ = n + 1;
    return segments;
  }

  bool size_agrees(std::size_t a, std::size_t b) const {
    const double r =
        static_cast<double>(std::max(a, b)) / static_cast<double>(std::max<std::size_t>(1, std::min(a, b)));
    return r <= settings_.part_size_ratio;
  }

  InstanceMask repair(const InstanceMask& base, const DepthImage& depth) {
    const Settings& s = settings_;
    const int W = base.width, H = base.height;
    const std::size_t N = base.data.size();
    int nb = 0, np = 0;
    for (std::size_t i = 0; i < N; ++i)
      nb = std::max<int>(nb, base.data[i]), np = std::max<int>(np, prev_mask_.data[i]);
    const auto nbs = static_cast<std::size_t>(nb) + 1, nps = static_cast<std::size_t>(np) + 1;

    // Stable pixels and how the frame's depth moved.
    std::vector<std::uint16_t> stable(N, 0);
    std::vector<std::int8_t> moved(N, 0);  // -1 farther, +1 closer, 0 unchanged or unknown
    for (std::size_t i = 0; i < N; ++i) {
      const float d = depth.data[i], dp = prev_depth_.data[i];
      if (!(d > 0.0f) || !std::isfinite(d)) continue;
      if (!(dp > 0.0f) || !std::isfinite(dp)) continue;
      if (std::abs(d - dp) <= s.stable_depth)
        stable[i] = prev_mask_.data[i];
      else
        moved[i] = d < dp ? 1 : -1;
    }
    std::vector<std::size_t> count(nbs * nps, 0), stable_total(nps, 0);
    std::vector<Region> base_region(nbs), prev_region(nps);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(W) + static_cast<std::size_t>(u);
        base_region[base.data[i]].add(u, v);
        prev_region[prev_mask_.data[i]].add(u, v);
        ++count[static_cast<std::size_t>(base.data[i]) * nps + stable[i]];
        ++stable_total[stable[i]];
      }
    for (Region& r : base_region) r.finish();
    for (Region& r : prev_region) r.finish();

    // 1. Anchors; each previous segment belongs to the base segment holding most of its pixels.
    std::vector<std::size_t> owner(nps, kNone);
    for (std::size_t p = 1; p < nps; ++p) {
      std::size_t best = 0;
      for (std::size_t b = 1; b < nbs; ++b) {
        const std::size_t c = count[b * nps + p];
        if (c < static_cast<std::size_t>(s.min_anchor_pixels) ||
            static_cast<double>(c) < static_cast<double>(s.min_anchor_share) * static_cast<double>(stable_total[p]))
          continue;
        if (c > best) best = c, owner[p] = b;
      }
    }
    std::vector<std::vector<std::uint16_t>> anchors(nbs);
    for (std::size_t p = 1; p < nps; ++p)
      if (owner[p] != kNone) anchors[owner[p]].push_back(static_cast<std::uint16_t>(p));

    InstanceMask out(W, H, 0);
    std::vector<std::uint8_t> taken(nps, 0);
    std::vector<std::vector<std::size_t>> pixels_of(nbs);
    for (std::size_t i = 0; i < N; ++i)
      if (base.data[i]) pixels_of[base.data[i]].push_back(i);

    // 2. Split the segments that hold two or more previous ones where the parts meet at a depth
    // step (a boundary the base missed); else the base's union stands (the earlier split was the
    // error) under its largest previous segment's id. One anchor names its segment.
    for (std::size_t b = 1; b < nbs; ++b) {
      if (anchors[b].empty()) continue;
      if (anchors[b].size() > 1 && s.split) {
        std::deque<std::size_t> queue;
        for (std::size_t i : pixels_of[b])
          if (stable[i] && owner[stable[i]] == b) out.data[i] = stable[i], queue.push_back(i);
        grow(base, static_cast<std::uint16_t>(b), depth, pixels_of[b], out, queue);
        // Pieces the seeds could not reach (a segment in parts): its largest previous segment.
        for (std::size_t i : pixels_of[b])
          if (!out.data[i]) out.data[i] = largest_anchor(anchors[b], b, count, nps);
        if (step_share(out, depth, pixels_of[b], [&](std::size_t i, std::size_t j) {
              return base.data[j] == b && out.data[i] != out.data[j];
            }) >= s.min_step_share) {
          ++stats_.split;
          for (std::uint16_t p : anchors[b]) taken[p] = 1;
          stats_.kept += static_cast<int>(anchors[b].size());
          continue;
        }
      }
      if (anchors[b].size() > 1) anchors[b] = {largest_anchor(anchors[b], b, count, nps)};
      taken[anchors[b].front()] = 1;
      ++stats_.kept;
      for (std::size_t i : pixels_of[b]) out.data[i] = anchors[b].front();
    }
    std::vector<std::uint16_t> lost;
    for (std::size_t p = 1; p < nps; ++p)
      if (prev_region[p].pixels > 0 && !taken[p]) lost.push_back(static_cast<std::uint16_t>(p));

    // 3. Restore previous segments the base left as background.
    std::vector<std::uint16_t> still_lost;
    for (std::uint16_t p : lost) {
      const std::size_t in_background = count[p];  // base id 0, stable id p
      if (s.restore && in_background >= static_cast<std::size_t>(s.min_part_pixels) &&
          2 * in_background >= stable_total[p]) {
        for (std::size_t i = 0; i < N; ++i)
          if (!base.data[i] && stable[i] == p) out.data[i] = p;
        ++stats_.restored, ++stats_.kept;
      } else {
        still_lost.push_back(p);
      }
    }
    lost.swap(still_lost);

    // 4. Orphans (no previous segment) adopt a lost id, largest orphan first, nearest lost first.
    std::vector<std::size_t> orphans;
    for (std::size_t b = 1; b < nbs; ++b)
      if (anchors[b].empty() && !pixels_of[b].empty()) orphans.push_back(b);
    std::stable_sort(orphans.begin(), orphans.end(),
                     [&](std::size_t a, std::size_t b) { return pixels_of[a].size() > pixels_of[b].size(); });
    for (std::size_t b : orphans) {
      std::size_t pick = kNone;
      double nearest = s.max_move_px;
      for (std::size_t j = 0; j < lost.size(); ++j) {
        const Region& pr = prev_region[lost[j]];
        const double d = pr.distance(base_region[b]);
        if (d <= nearest && size_agrees(pr.pixels, pixels_of[b].size())) nearest = d, pick = j;
      }
      std::uint16_t id = 0;
      if (pick != kNone) {
        id = lost[pick];
        lost.erase(lost.begin() + static_cast<std::ptrdiff_t>(pick));
        ++stats_.adopted, ++stats_.kept;
      } else {
        id = static_cast<std::uint16_t>(next_id_++);
        ++stats_.fresh;
      }
      for (std::size_t i : pixels_of[b]) out.data[i] = id;
    }

    // 5. Lost segments: a part of a one-anchor segment outside its anchor's previous pixels, of a
    // similar size, that came closer to the camera (a moved object, merged by the base).
    std::vector<std::uint8_t> split_once(nbs, 0), have_part(nbs, 0);
    std::vector<std::vector<std::size_t>> parts(nbs);
    for (std::uint16_t p : lost) {
      if (!s.split_moved) break;
      std::size_t best_b = kNone;
      double nearest = s.max_move_px;
      for (std::size_t b = 1; b < nbs; ++b) {
        if (anchors[b].size() != 1 || split_once[b]) continue;
        if (!have_part[b])
          parts[b] = outside_part(base, static_cast<std::uint16_t>(b), anchors[b].front(), pixels_of[b]),
          have_part[b] = 1;
        const std::vector<std::size_t>& part = parts[b];
        if (part.size() < static_cast<std::size_t>(s.min_part_pixels) ||
            !size_agrees(part.size(), prev_region[p].pixels))
          continue;
        std::size_t closer = 0;
        Region r;
        for (std::size_t i : part) {
          closer += moved[i] > 0;
          r.add(static_cast<int>(i % static_cast<std::size_t>(W)), static_cast<int>(i / static_cast<std::size_t>(W)));
        }
        r.finish();
        if (static_cast<double>(closer) < static_cast<double>(s.min_closer_share) * static_cast<double>(part.size()))
          continue;
        const double d = r.distance(prev_region[p]);
        if (d <= nearest) nearest = d, best_b = b;
      }
      if (best_b == kNone) continue;
      // The part, and the anchor's stable pixels, grown over the segment: the cut falls where
      // they meet, not at the margin; it stands if they meet at a depth step.
      const std::uint16_t q = anchors[best_b].front();
      std::deque<std::size_t> queue;
      for (std::size_t i : pixels_of[best_b]) out.data[i] = 0;
      for (std::size_t i : pixels_of[best_b]) {
        if (stable[i] == q) out.data[i] = q, queue.push_back(i);
      }
      for (std::size_t i : parts[best_b]) out.data[i] = p, queue.push_back(i);
      grow(base, static_cast<std::uint16_t>(best_b), depth, pixels_of[best_b], out, queue);
      for (std::size_t i : pixels_of[best_b])
        if (!out.data[i]) out.data[i] = q;
      const double share = step_share(out, depth, pixels_of[best_b], [&](std::size_t i, std::size_t j) {
        return base.data[j] == best_b && out.data[i] != out.data[j];
      });
      split_once[best_b] = 1;
      if (share < s.min_step_share) {  // one surface: the anchor's, newly seen
        for (std::size_t i : pixels_of[best_b]) out.data[i] = q;
        continue;
      }
      ++stats_.moved, ++stats_.kept;
    }
    return out;
  }

  /// Calls f(j) for the 4-neighbours j of pixel i of a W x H image.
  template <class F>
  static void for_each_neighbour(std::size_t i, int W, int H, F&& f) {
    const int u = static_cast<int>(i % static_cast<std::size_t>(W)),
              v = static_cast<int>(i / static_cast<std::size_t>(W));
    if (u + 1 < W) f(i + 1);
    if (u > 0) f(i - 1);
    if (v + 1 < H) f(i + static_cast<std::size_t>(W));
    if (v > 0) f(i - static_cast<std::size_t>(W));
  }

  /// Breadth-first growth of the labels in `out` over the pixels of base segment `b` (listed in
  /// `pixels`) from the labelled ones in `queue`: first only between neighbours whose depths differ
  /// by at most min_boundary_step (so that labels meet at depth steps), then over the rest.
  void grow(const InstanceMask& base, std::uint16_t b, const DepthImage& depth, const std::vector<std::size_t>& pixels,
            InstanceMask& out, std::deque<std::size_t>& queue) const {
    const int W = base.width, H = base.height;
    const float max_step = settings_.min_boundary_step;
    for (const bool smooth : {true, false}) {
      if (!smooth)
        for (std::size_t i : pixels)
          if (out.data[i]) queue.push_back(i);
      while (!queue.empty()) {
        const std::size_t i = queue.front();
        queue.pop_front();
        for_each_neighbour(i, W, H, [&](std::size_t j) {
          if (base.data[j] != b || out.data[j]) return;
          if (smooth &&
              !(std::abs(depth.data[i] - depth.data[j]) <= max_step && depth.data[i] > 0.0f && depth.data[j] > 0.0f))
            return;
          out.data[j] = out.data[i];
          queue.push_back(j);
        });
      }
    }
  }

  /// Of the pixel pairs (i in `pixels`, j its right, left, lower or upper neighbour with
  /// across(i, j)) with both depths valid, the share whose depths differ by more than
  /// min_boundary_step; 1 when there is no such pair.
  template <class Across>
  double step_share(const InstanceMask& out, const DepthImage& depth, const std::vector<std::size_t>& pixels,
                    Across&& across) const {
    const int W = out.width, H = out.height;
    std::size_t pairs = 0, steps = 0;
    for (std::size_t i : pixels) {
      for_each_neighbour(i, W, H, [&](std::size_t j) {
        if (!across(i, j)) return;
        const float a = depth.data[i], b = depth.data[j];
        if (!(a > 0.0f) || !(b > 0.0f) || !std::isfinite(a) || !std::isfinite(b)) return;
        ++pairs;
        steps += std::abs(a - b) > settings_.min_boundary_step;
      });
    }
    return pairs == 0 ? 1.0 : static_cast<double>(steps) / static_cast<double>(pairs);
  }

  static std::uint16_t largest_anchor(const std::vector<std::uint16_t>& anchors, std::size_t b,
                                      const std::vector<std::size_t>& count, std::size_t nps) {
    std::uint16_t best = anchors.front();
    for (std::uint16_t p : anchors)
      if (count[b * nps + p] > count[b * nps + best]) best = p;
    return best;
  }

  /// The largest 4-connected part of base segment `b` farther than boundary_px (Chebyshev) from
  /// every pixel that was segment `anchor` in the previous frame.
  std::vector<std::size_t> outside_part(const InstanceMask& base, std::uint16_t b, std::uint16_t anchor,
                                        const std::vector<std::size_t>& pixels) const {
    const int W = base.width, H = base.height, r = settings_.boundary_px;
    std::vector<std::uint8_t> outside(base.data.size(), 0);
    for (std::size_t i : pixels) {
      const int u = static_cast<int>(i % static_cast<std::size_t>(W)),
                v = static_cast<int>(i / static_cast<std::size_t>(W));
      bool near = false;
      for (int dv = -r; dv <= r && !near; ++dv)
        for (int du = -r; du <= r && !near; ++du) {
          const int nu = u + du, nv = v + dv;
          near = nu >= 0 && nv >= 0 && nu < W && nv < H && prev_mask_(nu, nv) == anchor;
        }
      outside[i] = near ? 0 : 1;
    }
    std::vector<std::size_t> best, part;
    std::vector<std::uint8_t> seen(base.data.size(), 0);
    for (std::size_t start : pixels) {
      if (!outside[start] || seen[start]) continue;
      part.clear();
      std::deque<std::size_t> queue{start};
      seen[start] = 1;
      while (!queue.empty()) {
        const std::size_t i = queue.front();
        queue.pop_front();
        part.push_back(i);
        for_each_neighbour(i, W, H, [&](std::size_t j) {
          if (base.data[j] != b || !outside[j] || seen[j]) return;
          seen[j] = 1;
          queue.push_back(j);
        });
      }
      if (part.size() > best.size()) best = part;
    }
    return best;
  }

  Base base_;
  Settings settings_;
  InstanceMask prev_mask_;
  DepthImage prev_depth_;
  Camera prev_camera_;
  int next_id_ = 1;
  RememberingStats stats_;
};

}  // namespace clutterest
