#pragma once
// Scores of a predicted instance mask against the true one (docs/segmentation.md):
//   IoU(p, t) = |p and t| / |p or t| over pixels, ids 1..N (0 is background in both masks);
//   matching: one-to-one, greedy by decreasing IoU (ties: smaller truth id, then prediction id);
//   mean_iou: over the counted true objects, the IoU of the prediction matched to each (IoU > 0),
//             0 when none is;
//   at IoU 0.5 (COCO's AP50 rule): a counted object matched with IoU >= 0.5 is a true positive;
//             a prediction matched to an uncounted object, or with >= 50 % of its pixels on
//             uncounted objects, is ignored (COCO's "ignore" regions); every other prediction is a
//             false positive. precision50 = TP / (TP + FP), recall50 = TP / objects;
//   ap50: COCO's 101-point interpolated average precision at IoU 0.5, predictions ranked by pixel
//             count (the segmenters give no confidence), pooled over every scored frame;
//   over-segmented object: two or more predictions lie with >= 50 % of their pixels on it;
//   under-segmented object: the prediction holding > 50 % of its pixels also holds > 50 % of
//             another true object's.
// "Counted" selects a subset of the true objects (e.g. those >= 50 % visible); by default all.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/image.hpp"

namespace clutterest {

/// Pixel counts of every (prediction, truth) id pair; row p, column t; index 0 = background.
struct MaskOverlap {
  int num_pred = 0;                ///< largest predicted id
  int num_truth = 0;               ///< largest true id
  std::vector<std::size_t> pairs;  ///< (num_pred + 1) x (num_truth + 1), row-major
  std::size_t at(int p, int t) const {
    return pairs[static_cast<std::size_t>(p) * static_cast<std::size_t>(num_truth + 1) + static_cast<std::size_t>(t)];
  }
  std::size_t pred_pixels(int p) const {
    std::size_t n = 0;
    for (int t = 0; t <= num_truth; ++t) n += at(p, t);
    return n;
  }
  std::size_t truth_pixels(int t) const {
    std::size_t n = 0;
    for (int p = 0; p <= num_pred; ++p) n += at(p, t);
    return n;
  }
  double iou(int p, int t) const {
    const std::size_t inter = at(p, t);
    const std::size_t uni = pred_pixels(p) + truth_pixels(t) - inter;
    return uni == 0 ? 0.0 : static_cast<double>(inter) / static_cast<double>(uni);
  }
};

inline MaskOverlap mask_overlap(const InstanceMask& pred, const InstanceMask& truth) {
  CLUTTEREST_CHECK(pred.width == truth.width && pred.height == truth.height,
                   "mask_overlap: the predicted mask is " + std::to_string(pred.width) + " x " +
                       std::to_string(pred.height) + ", the true one " + std::to_string(truth.width) + " x " +
                       std::to_string(truth.height));
  MaskOverlap m;
  for (const std::uint16_t id : pred.data) m.num_pred = std::max<int>(m.num_pred, id);
  for (const std::uint16_t id : truth.data) m.num_truth = std::max<int>(m.num_truth, id);
  m.pairs.assign(static_cast<std::size_t>(m.num_pred + 1) * static_cast<std::size_t>(m.num_truth + 1), 0);
  for (std::size_t i = 0; i < pred.data.size(); ++i) {
    ++m.pairs[static_cast<std::size_t>(pred.data[i]) * static_cast<std::size_t>(m.num_truth + 1) + truth.data[i]];
  }
  return m;
}

struct MaskMatch {
  int pred = 0;
  int truth = 0;
  double iou = 0.0;
};

/// One-to-one greedy matching by decreasing IoU over pairs with IoU >= min_iou and > 0.
inline std::vector<MaskMatch> match_masks(const MaskOverlap& m, double min_iou) {
  std::vector<MaskMatch> pairs;
  for (int p = 1; p <= m.num_pred; ++p) {
    for (int t = 1; t <= m.num_truth; ++t) {
      if (m.at(p, t) == 0) continue;
      const double v = m.iou(p, t);
      if (v >= min_iou) pairs.push_back({p, t, v});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const MaskMatch& a, const MaskMatch& b) {
    return std::tie(b.iou, a.truth, a.pred) < std::tie(a.iou, b.truth, b.pred);
  });
  std::vector<char> used_p(static_cast<std::size_t>(m.num_pred) + 1, 0),
      used_t(static_cast<std::size_t>(m.num_truth) + 1, 0);
  std::vector<MaskMatch> out;
  for (const MaskMatch& c : pairs) {
    if (used_p[static_cast<std::size_t>(c.pred)] || used_t[static_cast<std::size_t>(c.truth)]) continue;
    used_p[static_cast<std::size_t>(c.pred)] = used_t[static_cast<std::size_t>(c.truth)] = 1;
    out.push_back(c);
  }
  return out;
}

/// Per predicted id (index 0 .. largest id), the true id it is matched to by match_masks at
/// `min_iou`, 0 = none: what a run segmented from depth needs to score its estimates.
inline std::vector<int> matched_truth_ids(const InstanceMask& pred, const InstanceMask& truth, double min_iou = 0.5) {
  const MaskOverlap overlap = mask_overlap(pred, truth);
  std::vector<int> to(static_cast<std::size_t>(overlap.num_pred) + 1, 0);
  for (const MaskMatch& m : match_masks(overlap, min_iou)) to[static_cast<std::size_t>(m.pred)] = m.truth;
  return to;
}

/// One scored prediction for the AP curve: its rank score (pixel count) and whether it was a
/// true positive at IoU 0.5.
struct RankedPrediction {
  double score = 0.0;
  bool true_positive = false;
};

/// COCO's 101-point interpolated AP of pooled predictions against `num_objects` counted objects
/// (0 when there are none; ties in score: true positives first is not assumed, input order kept).
inline double average_precision(std::vector<RankedPrediction> ranked, int num_objects) {
  if (num_objects <= 0) return 0.0;
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const RankedPrediction& a, const RankedPrediction& b) { return a.score > b.score; });
  std::vector<double> precision, recall;
  int tp = 0;
  for (std::size_t i = 0; i < ranked.size(); ++i) {
    tp += ranked[i].true_positive ? 1 : 0;
    precision.push_back(static_cast<double>(tp) / static_cast<double>(i + 1));
    recall.push_back(static_cast<double>(tp) / num_objects);
  }
  for (std::size_t i = precision.size(); i-- > 1;) precision[i - 1] = std::max(precision[i - 1], precision[i]);
  double sum = 0.0;
  for (int r = 0; r <= 100; ++r) {
    const double level = r / 100.0;
    const auto it = std::lower_bound(recall.begin(), recall.end(), level - 1e-12);
    if (it != recall.end()) sum += precision[static_cast<std::size_t>(it - recall.begin())];
  }
  return sum / 101.0;
}

/// Sums over one or more frames (add with +=); the rates are derived.
struct SegmentationScore {
  int objects = 0;         ///< counted true objects with at least one pixel
  int predictions = 0;     ///< predictions not ignored
  int true_positives = 0;  ///< at IoU 0.5
  double iou_sum = 0.0;    ///< of the counted objects' matched IoU
  int over_segmented = 0;
  int under_segmented = 0;
  std::vector<RankedPrediction> ranked;

  double mean_iou() const { return objects == 0 ? 0.0 : iou_sum / objects; }
  double precision50() const { return predictions == 0 ? 0.0 : static_cast<double>(true_positives) / predictions; }
  double recall50() const { return objects == 0 ? 0.0 : static_cast<double>(true_positives) / objects; }
  double ap50() const { return average_precision(ranked, objects); }

  SegmentationScore& operator+=(const SegmentationScore& o) {
    objects += o.objects;
    predictions += o.predictions;
    true_positives += o.true_positives;
    iou_sum += o.iou_sum;
    over_segmented += o.over_segmented;
    under_segmented += o.under_segmented;
    ranked.insert(ranked.end(), o.ranked.begin(), o.ranked.end());
    return *this;
  }
};

/// Scores `pred` against `truth`. `counted[t - 1]` says whether true id t is counted (empty: all;
/// otherwise one flag per id up to the largest true id).
inline SegmentationScore score_segmentation(const InstanceMask& pred, const InstanceMask& truth,
                                            const std::vector<bool>& counted = {}) {
  const MaskOverlap m = mask_overlap(pred, truth);
  CLUTTEREST_CHECK(counted.empty() || counted.size() >= static_cast<std::size_t>(m.num_truth),
                   "score_segmentation: " + std::to_string(counted.size()) + " counted flags for true ids up to " +
                       std::to_string(m.num_truth));
  const auto counts = [&](int t) { return counted.empty() || counted[static_cast<std::size_t>(t - 1)]; };
  std::vector<std::size_t> tp_pixels(static_cast<std::size_t>(m.num_truth) + 1),
      pp_pixels(static_cast<std::size_t>(m.num_pred) + 1);
  for (int t = 0; t <= m.num_truth; ++t) tp_pixels[static_cast<std::size_t>(t)] = m.truth_pixels(t);
  for (int p = 0; p <= m.num_pred; ++p) pp_pixels[static_cast<std::size_t>(p)] = m.pred_pixels(p);

  SegmentationScore s;
  std::vector<double> matched_iou(static_cast<std::size_t>(m.num_truth) + 1, 0.0);
  for (const MaskMatch& c : match_masks(m, 0.0)) matched_iou[static_cast<std::size_t>(c.truth)] = c.iou;
  std::vector<int> match50_of_pred(static_cast<std::size_t>(m.num_pred) + 1, 0);
  for (const MaskMatch& c : match_masks(m, 0.5)) match50_of_pred[static_cast<std::size_t>(c.pred)] = c.truth;

  for (int t = 1; t <= m.num_truth; ++t) {
    if (tp_pixels[static_cast<std::size_t>(t)] == 0 || !counts(t)) continue;
    ++s.objects;
    s.iou_sum += matched_iou[static_cast<std::size_t>(t)];
    int parts = 0;
    int holder = 0;  // the prediction with > 50 % of t's pixels
    for (int p = 1; p <= m.num_pred; ++p) {
      if (pp_pixels[static_cast<std::size_t>(p)] > 0 && 2 * m.at(p, t) >= pp_pixels[static_cast<std::size_t>(p)])
        ++parts;
      if (2 * m.at(p, t) > tp_pixels[static_cast<std::size_t>(t)]) holder = p;
    }
    s.over_segmented += parts >= 2 ? 1 : 0;
    bool merged = false;
    for (int o = 1; holder != 0 && o <= m.num_truth; ++o) {
      merged = merged || (o != t && 2 * m.at(holder, o) > tp_pixels[static_cast<std::size_t>(o)]);
    }
    s.under_segmented += merged ? 1 : 0;
  }
  for (int p = 1; p <= m.num_pred; ++p) {
    const std::size_t n = pp_pixels[static_cast<std::size_t>(p)];
    if (n == 0) continue;
    const int t = match50_of_pred[static_cast<std::size_t>(p)];
    std::size_t on_uncounted = 0;
    for (int o = 1; o <= m.num_truth; ++o) on_uncounted += counts(o) ? 0 : m.at(p, o);
    if ((t != 0 && !counts(t)) || (t == 0 && 2 * on_uncounted >= n)) continue;  // ignored
    ++s.predictions;
    s.true_positives += t != 0 ? 1 : 0;
    s.ranked.push_back({static_cast<double>(n), t != 0});
  }
  return s;
}

}  // namespace clutterest
