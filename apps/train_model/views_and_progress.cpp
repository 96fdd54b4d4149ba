#include "views_and_progress.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "clutterest/estimate/model_io.hpp"

namespace train_model {

using namespace clutterest;
namespace fs = std::filesystem;

std::string clock_text(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

void prepare_views(const Options& o, const std::vector<ObjectModel>& objects, const DatasetSettings& ds, bool tty,
                   const std::function<double()>& elapsed, std::vector<PreparedView>& views,
                   std::vector<PreparedView>& val_views) {
  std::uint64_t key = derive_seed(o.seed, o.views * 1000003ull + kModelInputVersion);
  if (o.profile == "varied") key = derive_seed(key, 0x7A21EDull);  // the paper profile keeps its old key
  if (o.profile == "tilted") key = derive_seed(key, 0x711EDull);
  const std::string cache = o.work + "/views.bin";
  if (fs::exists(cache)) {
    try {
      views = load_views(cache, key);
      std::fprintf(stderr, "loaded %zu views from %s\n", views.size(), cache.c_str());
    } catch (const Error& e) {
      std::fprintf(stderr, "ignoring the view cache (%s)\n", e.what());
      views.clear();
    }
  }
  if (views.size() != o.views) {
    views = generate_views(objects, ds, 0, o.views, [&](std::size_t done) {
      if (tty || done == o.views || done % 2560 == 0)
        std::fprintf(stderr, "%srendering views %zu/%zu (%.0f views/s)%s", tty ? "\r" : "", done, o.views,
                     double(done) / std::max(1e-9, elapsed()), tty && done < o.views ? "" : "\n");
    });
    save_views(cache, views, key);
  }
  // Validation views: another seed (never used for training).
  DatasetSettings vs = ds;
  vs.seed = derive_seed(o.seed, 0xA11DA7E);
  val_views = generate_views(objects, vs, 0, o.validation, [](std::size_t) {});
}

void print_progress(const Options& o, bool tty, double seconds, long step, long epoch, double ema_shape,
                    double ema_scale, double samples_per_second) {
  const double budget = o.minutes * 60.0;
  double frac = o.minutes > 0.0 ? seconds / budget : 0.0;
  if (o.steps > 0) frac = std::max(frac, double(step) / double(o.steps));
  frac = std::min(frac, 1.0);
  const double eta = frac > 0 ? seconds / frac - seconds : 0.0;
  char bar[31];
  const int filled = static_cast<int>(frac * 30);
  for (int k = 0; k < 30; ++k) bar[k] = k < filled ? '#' : '.';
  bar[30] = 0;
  std::fprintf(stderr, "%s[%s] %3.0f%% step %ld epoch %ld  shape %.4f  scale %.4f  %.0f samples/s  ETA %s%s",
               tty ? "\r" : "", bar, 100 * frac, step, epoch, ema_shape, ema_scale, samples_per_second,
               clock_text(eta).c_str(), tty ? "" : "\n");
}

}  // namespace train_model
