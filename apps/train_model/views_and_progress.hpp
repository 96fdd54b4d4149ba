#pragma once
// train_model's options, its training views (rendered once and cached, plus held-out validation
// views) and its progress line (views_and_progress.cpp).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "clutterest/objects/object_model.hpp"
#include "clutterest/train/dataset.hpp"

namespace train_model {

struct Options {
  std::size_t views = 20000;
  std::size_t validation = 256;
  double minutes = 62.0;
  long steps = 0;  // 0 = until the time budget
  int batch = 32;
  float lr = 1e-4f;
  float scale_lr = 0.0f;  // 0 = lr
  int threads = 2;
  std::uint64_t seed = 1;
  std::string out = "models/default.clt";
  std::string work = "build/train/run";
  double checkpoint_seconds = 300.0;
  bool resume = false;
  bool scale = true;
  bool overwrite = false;
  std::string profile = "varied";
  std::string init;                        // start both networks from this model file
  float clip = 0.0f;                       // global gradient-norm clip (0 = off)
  bool encoder_kernel = true;              // false: --eigen-encoder (the arithmetic before 2026-12-25)
  float shell = 0.005f;                    // shape label shell width
  std::string shell_units = "normalised";  // normalised | metres
  // Shape queries per example (labels.hpp, ShapeQuerySettings): uniform, near the surface (sigma),
  // on it, near the prism.
  int uniform_queries = 512, near_queries = 512, surface_queries = 256, guide_queries = 256;
  float near_sigma = 0.02f;
};

/// "h:mm:ss".
std::string clock_text(double seconds);

/// The training views from the cache in o.work (when it holds o.views views of this seed and
/// input version) or rendered and cached; `val_views`: o.validation views of another seed.
void prepare_views(const Options& o, const std::vector<clutterest::ObjectModel>& objects,
                   const clutterest::DatasetSettings& ds, bool tty, const std::function<double()>& elapsed,
                   std::vector<clutterest::PreparedView>& views, std::vector<clutterest::PreparedView>& val_views);

/// One progress line (a bar on a terminal): fraction of the budget, step, losses, speed, ETA.
void print_progress(const Options& o, bool tty, double seconds, long step, long epoch, double ema_shape,
                    double ema_scale, double samples_per_second);

}  // namespace train_model
