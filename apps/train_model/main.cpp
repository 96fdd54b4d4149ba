// train_model: trains the shape and the scale hyper-networks of the prism-guided estimators
// (binary cross-entropy, Adam, batch 32) on views rendered like the simulator's (train/views.hpp),
// with a progress bar, periodic checkpoints, resume, and the final model file.
//
//   train_model --views 20000 --minutes 62 --out models/default.clt --work build/train/run
// --profile varied (default), paper or tilted chooses the training views (train/views.hpp); --init
// starts from an existing model file.

#include "clutterest/train/dataset.hpp"

#include <CLI/CLI.hpp>
#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <optional>

#include "clutterest/objects/catalogue.hpp"
#include "clutterest/estimate/model_io.hpp"
#include "clutterest_app/cli.hpp"
#include "views_and_progress.hpp"

using namespace clutterest;
using namespace train_model;
namespace fs = std::filesystem;

namespace {
/// The shape query mix as recorded in the model file: uniform / near (sigma) / on / guide.
std::string query_mix(const train_model::Options& o) {
  char b[128];
  std::snprintf(b, sizeof b, "%d/%d(%g)/%d/%d", o.uniform_queries, o.near_queries, o.near_sigma, o.surface_queries,
                o.guide_queries);
  return b;
}

int run(int argc, char** argv) {
  Options o;
  CLI::App app{"Train the shape and scale hyper-networks of clutterest"};
  app.add_option("--views", o.views, "training views (rendered once, cached)");
  app.add_option("--validation", o.validation, "held-out validation views (loss only)");
  app.add_option("--minutes", o.minutes, "training time budget (minutes)");
  app.add_option("--steps", o.steps, "stop after this many steps (0 = time budget only)");
  app.add_option("--batch", o.batch, "batch size");
  app.add_option("--lr", o.lr, "Adam learning rate (shape network)");
  app.add_option("--scale-lr", o.scale_lr, "Adam learning rate of the scale network (0 = --lr)");
  app.add_option("--threads", o.threads, "threads (0 = all cores)");
  app.add_option("--seed", o.seed, "seed of the training views and of the training");
  app.add_option("--out", o.out, "final model file");
  app.add_option("--work", o.work, "work directory: view cache, checkpoints, loss log");
  app.add_option("--checkpoint-seconds", o.checkpoint_seconds, "seconds between checkpoints");
  app.add_flag("--resume", o.resume, "continue from the checkpoints in --work");
  app.add_flag("--overwrite", o.overwrite, "replace an existing --out model file");
  app.add_flag("!--no-scale", o.scale, "train the shape network only");
  app.add_flag("!--eigen-encoder", o.encoder_kernel,
               "the encoders' layers through Eigen's product, as for the models trained before 2026-12-25 "
               "(the fused kernel's sums differ in the last bits; a run with it does not repeat theirs bit for bit)");
  app.add_option("--profile", o.profile, "training view distribution (train/views.hpp): paper, varied or tilted")
      ->check(CLI::IsMember({"paper", "varied", "tilted"}))
      ->capture_default_str();
  app.add_option("--clip", o.clip, "scale each network's batch gradient down to this L2 norm when larger (0 = off)");
  app.add_option("--shell", o.shell, "shape labels: 1 within this distance of the true surface (units: --shell-units)")
      ->capture_default_str();
  app.add_option("--shell-units", o.shell_units,
                 "unit of --shell: normalised (the un-scaled normalised units the "
                 "queries live in) or metres (on the object)")
      ->check(CLI::IsMember({"normalised", "metres"}))
      ->capture_default_str();
  app.add_option("--uniform-queries", o.uniform_queries, "shape queries per example, uniform in the box")
      ->capture_default_str();
  app.add_option("--near-queries", o.near_queries, "shape queries per example near the true surface")
      ->capture_default_str();
  app.add_option("--near-sigma", o.near_sigma, "offset sigma of the near-surface queries (normalised units)")
      ->capture_default_str();
  app.add_option("--surface-queries", o.surface_queries, "shape queries per example on the true surface")
      ->capture_default_str();
  app.add_option("--guide-queries", o.guide_queries, "shape queries per example near the prism points")
      ->capture_default_str();
  app.add_option("--init", o.init, "start both networks from this model file (fine-tuning; fresh Adam moments)");
  if (!clutterest_app::parse_args(app, argc, argv)) return 0;
  // Keep the large, short-lived training matrices in the heap: without this every forward pass
  // maps and faults in fresh pages (measured 4x slower steps).
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  try {
    CLUTTEREST_CHECK(o.batch > 0 && o.views >= static_cast<std::size_t>(o.batch),
                     "need --batch > 0 and at least one batch of views");
    CLUTTEREST_CHECK(o.minutes > 0.0 || o.steps > 0, "need --minutes > 0 or --steps > 0");
    // Checked before any work: a model file is never replaced unless asked.
    CLUTTEREST_CHECK(o.overwrite || !fs::exists(o.out),
                     "model file '" + o.out + "' exists (pass --overwrite to replace it, or another --out)");
    // The starting model is read before any work too: a bad file fails in a second, not after
    // the views are rendered.
    std::optional<PrismGuidedModel> start;
    if (!o.init.empty()) start = load_prism_guided_model(o.init);
    fs::create_directories(o.work);
    const auto objects = ycb_catalogue();
    DatasetSettings ds;
    ds.seed = o.seed;
    ds.threads = o.threads;
    ds.view = ViewSettings::named(o.profile);
    CLUTTEREST_CHECK(o.shell > 0.0f && std::isfinite(o.shell), "--shell must be a positive distance");
    ds.examples.shape_queries.surface_threshold = o.shell;
    ds.examples.shape_queries.uniform = o.uniform_queries;
    ds.examples.shape_queries.near_surface = o.near_queries;
    ds.examples.shape_queries.on_surface = o.surface_queries;
    ds.examples.shape_queries.near_guide = o.guide_queries;
    ds.examples.shape_queries.near_sigma = o.near_sigma;
    ds.examples.shape_queries.validate();
    ds.examples.shell_units = o.shell_units == "metres" ? ShellUnits::metres : ShellUnits::normalised;
    const bool tty = isatty(2);
    const auto t_start = std::chrono::steady_clock::now();
    auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count(); };

    // ---- views: rendered once, cached; validation views from another seed ----------------------
    std::vector<PreparedView> views, val_views;
    prepare_views(o, objects, ds, tty, elapsed, views, val_views);
    std::fprintf(stderr, "views ready after %s\n", clock_text(elapsed()).c_str());

    // ---- networks ---------------------------------------------------------------------------
    TrainerSettings shape_ts, scale_ts;
    shape_ts.adam.lr = o.lr;
    scale_ts.adam.lr = o.scale_lr > 0.0f ? o.scale_lr : o.lr;
    shape_ts.threads = scale_ts.threads = o.threads;
    shape_ts.clip_norm = scale_ts.clip_norm = o.clip;
    shape_ts.encoder_kernel = scale_ts.encoder_kernel = o.encoder_kernel;
    nn::HyperNetwork shape_net(shape_architecture(), derive_seed(o.seed, 11));
    nn::HyperNetwork scale_net(scale_architecture(), derive_seed(o.seed, 12));
    if (start) {
      shape_net = std::move(start->shape);
      scale_net = std::move(start->scale);
      std::fprintf(stderr, "networks start from %s (%s steps)\n", o.init.c_str(),
                   start->file.meta("train_steps").c_str());
    }
    HyperTrainer shape(std::move(shape_net), shape_ts);
    HyperTrainer scale(std::move(scale_net), scale_ts);
    const std::string shape_ckpt = o.work + "/shape.ckpt", scale_ckpt = o.work + "/scale.ckpt";
    if (o.resume && fs::exists(shape_ckpt)) {
      shape.load_checkpoint(shape_ckpt);
      if (o.scale && fs::exists(scale_ckpt)) scale.load_checkpoint(scale_ckpt);
      std::fprintf(stderr, "resumed at step %ld\n", shape.steps());
    }
    const ExampleSettings& es = ds.examples;
    // Fixed validation examples.
    std::vector<TrainingExample> val_shape(val_views.size()), val_scale(val_views.size());
    parallel_for(val_views.size(), o.threads, [&](std::size_t i) {
      val_shape[i] = shape_example(val_views[i], objects, es, derive_seed(99, i));
      val_scale[i] = scale_example(val_views[i], es, derive_seed(98, i));
    });
    std::vector<const TrainingExample*> vsp, vcp;
    for (std::size_t i = 0; i < val_views.size(); ++i) {
      vsp.push_back(&val_shape[i]);
      vcp.push_back(&val_scale[i]);
    }

    // ---- training loop ----------------------------------------------------------------------
    const std::size_t per_epoch = views.size() / static_cast<std::size_t>(o.batch);
    std::ofstream log(o.work + "/loss.csv", o.resume ? std::ios::app : std::ios::trunc);
    if (!o.resume)
      log << "step,epoch,seconds,shape_loss,shape_acc,scale_loss,scale_acc,val_shape_loss,val_shape_acc,val_scale_loss,"
             "val_scale_acc\n";
    const double budget = o.minutes * 60.0;
    const auto t_train = std::chrono::steady_clock::now();
    auto train_elapsed = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_train).count();
    };
    double last_ckpt = 0.0, last_print = -1e9, ema_shape = -1, ema_scale = -1;
    double max_norm_shape = 0.0, max_norm_scale = 0.0;  // since the last validation
    long step0 = shape.steps();
    std::vector<TrainingExample> bs(static_cast<std::size_t>(o.batch)), bc(static_cast<std::size_t>(o.batch));
    std::vector<std::size_t> order;
    long epoch_of_order = -1;
    auto metadata = [&] {
      return std::vector<std::pair<std::string, std::string>>{{"train_steps", std::to_string(shape.steps())},
                                                              {"train_views", std::to_string(views.size())},
                                                              {"train_seed", std::to_string(o.seed)},
                                                              {"train_batch", std::to_string(o.batch)},
                                                              {"train_lr", std::to_string(o.lr)},
                                                              {"train_profile", o.profile},
                                                              {"train_init", o.init},
                                                              {"train_clip", std::to_string(o.clip)},
                                                              {"train_shell", std::to_string(o.shell)},
                                                              {"train_shell_units", o.shell_units},
                                                              {"train_queries", query_mix(o)},
                                                              {"train_encoder", o.encoder_kernel ? "kernel" : "eigen"},
                                                              {"trainer", "apps/train_model"}};
    };
    auto save_all = [&] {
      shape.save_checkpoint(shape_ckpt + ".tmp");
      fs::rename(shape_ckpt + ".tmp", shape_ckpt);
      if (o.scale) {
        scale.save_checkpoint(scale_ckpt + ".tmp");
        fs::rename(scale_ckpt + ".tmp", scale_ckpt);
      }
      save_model(o.work + "/model.clt", shape.net, scale.net, metadata());
    };
    for (;;) {
      const long step = shape.steps();
      const double t = train_elapsed();
      if ((o.steps > 0 && step >= o.steps) || (o.minutes > 0.0 && t >= budget)) break;
      const long epoch = step / static_cast<long>(per_epoch);
      if (epoch != epoch_of_order) {  // a seeded permutation per epoch
        order.resize(views.size());
        std::iota(order.begin(), order.end(), 0);
        Rng rng(derive_seed(o.seed, 5000 + static_cast<std::uint64_t>(epoch)));
        for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
        epoch_of_order = epoch;
      }
      const std::size_t base =
          static_cast<std::size_t>(step % static_cast<long>(per_epoch)) * static_cast<std::size_t>(o.batch);
      parallel_for(static_cast<std::size_t>(o.batch), o.threads, [&](std::size_t i) {
        const PreparedView& v = views[order[base + i]];
        const std::uint64_t sd = derive_seed(derive_seed(o.seed, 7000 + static_cast<std::uint64_t>(step)), i);
        bs[i] = shape_example(v, objects, es, sd);
        if (o.scale) bc[i] = scale_example(v, es, derive_seed(sd, 1));
      });
      std::vector<const TrainingExample*> ps, pc;
      for (int i = 0; i < o.batch; ++i) {
        ps.push_back(&bs[static_cast<std::size_t>(i)]);
        pc.push_back(&bc[static_cast<std::size_t>(i)]);
      }
      const BatchLoss ls = shape.step(ps);
      BatchLoss lc;
      if (o.scale) lc = scale.step(pc);
      ema_shape = ema_shape < 0 ? ls.loss : 0.98 * ema_shape + 0.02 * ls.loss;
      ema_scale = ema_scale < 0 ? lc.loss : 0.98 * ema_scale + 0.02 * lc.loss;
      max_norm_shape = std::max(max_norm_shape, ls.grad_norm);
      max_norm_scale = std::max(max_norm_scale, lc.grad_norm);
      const long done = shape.steps() - step0;
      const double t2 = train_elapsed();
      const bool validate = shape.steps() % 200 == 0;
      if (validate) {
        const BatchLoss a = shape.evaluate(vsp);
        const BatchLoss b = o.scale ? scale.evaluate(vcp) : BatchLoss{};
        log << shape.steps() << "," << epoch << "," << t2 << "," << ls.loss << "," << ls.accuracy << "," << lc.loss
            << "," << lc.accuracy << "," << a.loss << "," << a.accuracy << "," << b.loss << "," << b.accuracy << "\n";
        log.flush();
        std::fprintf(stderr,
                     "%sstep %ld  validation: shape %.4f (acc %.3f)  scale %.4f (acc %.3f)  largest gradient norm: "
                     "shape %.3g scale %.3g\n",
                     tty ? "\n" : "", shape.steps(), a.loss, a.accuracy, b.loss, b.accuracy, max_norm_shape,
                     max_norm_scale);
        max_norm_shape = max_norm_scale = 0.0;
      }
      if (t2 - last_print >= (tty ? 1.0 : 30.0)) {
        last_print = t2;
        print_progress(o, tty, t2, shape.steps(), epoch, ema_shape, ema_scale,
                       double(done) * o.batch / std::max(1e-9, t2));
      }
      if (t2 - last_ckpt >= o.checkpoint_seconds) {
        last_ckpt = t2;
        save_all();
      }
    }
    save_all();
    fs::path out(o.out);
    if (out.has_parent_path()) fs::create_directories(out.parent_path());
    save_model(o.out, shape.net, scale.net, metadata());
    std::fprintf(stderr, "\ndone: %ld steps (%ld this run) in %s; model written to %s (%ju bytes)\n", shape.steps(),
                 shape.steps() - step0, clock_text(train_elapsed()).c_str(), o.out.c_str(),
                 static_cast<std::uintmax_t>(fs::file_size(out)));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train_model: %s\n", e.what());
    return 1;
  }
  return 0;
}
}  // namespace

// Parse errors and anything that escapes: one line on stderr, non-zero exit (clutterest_app/cli.hpp).
int main(int argc, char** argv) { return clutterest_app::run_main(argc, argv, run); }
