#pragma once
// Calibration of a confidence field (docs/training.md, "Is the field calibrated?"): a confidence
// c in [0, 1] is calibrated when, among the queries given c, a fraction c are positive. The
// reliability diagram bins the queries by confidence (equal-width bins over [0, 1]) and compares
// each bin's mean confidence with its positive rate; the expected calibration error is the
// query-weighted mean gap:
//   ECE = sum_b (n_b / N) |acc_b - conf_b|,   MCE = max_b |acc_b - conf_b| (bins with n_b > 0),
//   Brier = mean (c - y)^2.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"

namespace clutterest {

struct ReliabilityBin {
  double lo = 0.0, hi = 0.0;  ///< the bin's confidence range [lo, hi) ([lo, 1] for the last)
  std::int64_t count = 0;
  double mean_confidence = 0.0;  ///< 0 when count == 0
  double positive_rate = 0.0;    ///< fraction of label-1 queries; 0 when count == 0
};

struct Reliability {
  std::vector<ReliabilityBin> bins;
  std::int64_t count = 0;
  double ece = 0.0;
  double mce = 0.0;
  double brier = 0.0;
  double mean_confidence = 0.0;
  double positive_rate = 0.0;
};

/// Accumulates (confidence, label) pairs; cheap to merge (one per thread or per view).
class ReliabilityAccumulator {
 public:
  explicit ReliabilityAccumulator(int bins = 10)
      : n_(static_cast<std::size_t>(bins), 0), conf_(n_.size(), 0.0), pos_(n_.size(), 0.0) {
    CLUTTEREST_CHECK(bins >= 1 && bins <= 1000,
                     "ReliabilityAccumulator: bins must be in [1, 1000], got " + std::to_string(bins));
  }

  int bins() const { return static_cast<int>(n_.size()); }

  /// One query: its confidence in [0, 1] and its label (0 or 1).
  void add(double confidence, double label) {
    CLUTTEREST_CHECK(std::isfinite(confidence) && confidence >= 0.0 && confidence <= 1.0,
                     "ReliabilityAccumulator: confidence must be in [0, 1], got " + std::to_string(confidence));
    CLUTTEREST_CHECK(label == 0.0 || label == 1.0,
                     "ReliabilityAccumulator: label must be 0 or 1, got " + std::to_string(label));
    const std::size_t b =
        std::min(n_.size() - 1, static_cast<std::size_t>(confidence * static_cast<double>(n_.size())));
    ++n_[b];
    conf_[b] += confidence;
    pos_[b] += label;
    brier_ += (confidence - label) * (confidence - label);
  }

  void merge(const ReliabilityAccumulator& o) {
    CLUTTEREST_CHECK(o.n_.size() == n_.size(), "ReliabilityAccumulator: cannot merge different bin counts");
    for (std::size_t b = 0; b < n_.size(); ++b) n_[b] += o.n_[b], conf_[b] += o.conf_[b], pos_[b] += o.pos_[b];
    brier_ += o.brier_;
  }

  Reliability result() const {
    Reliability r;
    const double w = 1.0 / static_cast<double>(n_.size());
    double conf = 0.0, pos = 0.0;
    for (std::size_t b = 0; b < n_.size(); ++b) {
      r.count += n_[b];
      conf += conf_[b];
      pos += pos_[b];
    }
    for (std::size_t b = 0; b < n_.size(); ++b) {
      ReliabilityBin x;
      x.lo = w * static_cast<double>(b);
      x.hi = b + 1 == n_.size() ? 1.0 : w * static_cast<double>(b + 1);
      x.count = n_[b];
      if (n_[b] > 0) {
        x.mean_confidence = conf_[b] / static_cast<double>(n_[b]);
        x.positive_rate = pos_[b] / static_cast<double>(n_[b]);
        const double gap = std::abs(x.positive_rate - x.mean_confidence);
        r.ece += static_cast<double>(n_[b]) * gap;
        r.mce = std::max(r.mce, gap);
      }
      r.bins.push_back(x);
    }
    if (r.count > 0) {
      const double n = static_cast<double>(r.count);
      r.ece /= n;
      r.brier = brier_ / n;
      r.mean_confidence = conf / n;
      r.positive_rate = pos / n;
    }
    return r;
  }

 private:
  std::vector<std::int64_t> n_;
  std::vector<double> conf_, pos_;
  double brier_ = 0.0;
};

}  // namespace clutterest
