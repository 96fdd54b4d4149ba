// eval_shapes: held-out evaluation of shape completion on partial views rendered like the
// simulator's (train/views.hpp, seeds never used in training). Compares, per category, the mean
// Chamfer distance (both variants) of
//   ours            the prism-guided learned estimators (the model file),
//   visible         the visible points only,
//   extruded        the extruded prism from the dense image mask (sensing/view_prism.hpp),
//   prism_implicit  the analytic PrismImplicit through the same refiner and estimators,
//   oracle          an independent sampling of the true surface (the floor of the metric),
//   paper           the same networks with the paper's refinement (Gaussian proposals, Adam lr
//                   0.1, 20 iterations, keep 1 - g < 0.2; prism_guided.hpp),
//   paper_seen      the same plus the observed points, on ours' scale (`--estimator paper-seen`),
//   union           ours' points together with the paper's on ours' scale (`--estimator union`),
// and the mean relative error of the estimated scale factors.
//
//   eval_shapes --views 240 --seed 1000003 --json out/eval.json --markdown docs/results.md
// --profile varied / shifted draws the views from the shipped model's training distribution /
// from poses and sensors outside it (ViewSettings::varied, ViewSettings::shifted).
// With --occluded it evaluates on Bullet bin scenes by visible fraction instead (occluded.hpp):
//   eval_shapes --occluded --scenes 10 --seed 7100001 --json out/occluded.json
// With --calibration it measures the fields against the truth (calibration.hpp):
//   eval_shapes --calibration --views 240 --seed 2000003 --json out/cal.json --png out/cal.png

#include "clutterest/estimate/prism_guided.hpp"
#include "clutterest/estimate/union_shape.hpp"

#include <CLI/CLI.hpp>
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "clutterest/eval/metrics.hpp"
#include "clutterest/sensing/view_prism.hpp"
#include "clutterest/geometry/sampling.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest/estimate/model_io.hpp"
#include "clutterest/train/examples.hpp"
#include "clutterest/train/views.hpp"
#include "clutterest_app/atomic_file.hpp"
#include "clutterest_app/default_model.hpp"
#include "clutterest_app/estimators.hpp"
#include "clutterest_app/json.hpp"
#include "clutterest_app/obj_loader.hpp"
#include "clutterest_app/cli.hpp"
#include "calibration.hpp"
#include "held_out.hpp"
#include "markdown.hpp"
#include "occluded.hpp"

using namespace clutterest;
using clutterest_app::json;
using eval_shapes::write_markdown_section;

namespace {

using eval_shapes::kNumMethods;
using eval_shapes::ViewResult;
using Optimizer = OptimizerChoice<AdamOptimizer, GradientDescent, MomentumDescent>;

/// The optimiser called `name` at the learning rate the estimator set.
void use_optimizer(Optimizer& o, const std::string& name) {
  const float lr = learning_rate(o);
  o = Optimizer(name);
  set_learning_rate(o, lr);
}

int run(int argc, char** argv) {
  int views = 240;
  std::uint64_t seed = 1000003;
  std::string model_path, objects_dir, json_path, markdown_path;
  int threads = 2, truth_points = 4096;
  CLI::App app{"Held-out evaluation of shape completion on partial top-down views"};
  app.add_option("--views", views, "number of held-out views");
  CLI::Option* seed_opt = app.add_option("--seed", seed, "seed of the held-out views (training uses --seed 1 streams)");
  app.add_option("--model", model_path,
                 "model file (default: $CLUTTEREST_MODEL, else <prefix>/share/clutterest/models/"
                 "default.clt, else the source tree's models/default.clt)");
  app.add_option("--objects", objects_dir, "directory of .obj objects instead of the catalogue");
  app.add_option("--json", json_path, "write the results as JSON");
  app.add_option("--markdown", markdown_path, "write the table into this markdown file (marked section)");
  app.add_option("--threads", threads, "threads (0 = all cores)");
  app.add_option("--truth-points", truth_points, "surface samples of the true shape");
  std::string profile = "paper";
  app.add_option("--profile", profile, "held-out view distribution (train/views.hpp): paper, varied or shifted")
      ->check(CLI::IsMember({"paper", "varied", "shifted", "tilted"}))
      ->capture_default_str();
  float shape_lr = -1, jitter = -1, keep_fraction = -1, max_uncertainty = -1, converged_step = 0;
  Eigen::Index union_proposals = 16384;
  float union_voxel = 0.0f;
  int iterations = -1, proposals = -1, gaussian = -1;
  std::string optimizer = "adam";
  app.add_option("--optimizer", optimizer,
                 "optimiser of the shape refinement (ours and paper; refine/optimizers.hpp), "
                 "at the estimators' learning rates")
      ->check(CLI::IsMember({"adam", "gd", "momentum"}))
      ->capture_default_str();
  app.add_option("--shape-lr", shape_lr, "override: learning rate of the shape refinement");
  app.add_option("--jitter", jitter, "override: jitter of the prism proposals");
  app.add_option("--keep-fraction", keep_fraction, "override: relative acceptance (0 = absolute)");
  app.add_option("--max-uncertainty", max_uncertainty, "override: absolute acceptance threshold");
  app.add_option("--iterations", iterations, "override: refinement iterations");
  app.add_option(
         "--union-proposals", union_proposals,
         "held-out views: Gaussian proposals of the union's paper part (the union-calibrated-4096 estimator: 4096)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--union-voxel", union_voxel,
                 "held-out views: > 0 = the union's paper part capped by a stratified subsample over voxels of this "
                 "size (normalised units)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--converged-step", converged_step,
                 "convergence skipping of ours and the paper's refinement: freeze proposals after 2 steps shorter than "
                 "this (0 = off)");
  app.add_option("--proposals", proposals, "override: prism proposals");
  app.add_option("--gaussian", gaussian, "override: Gaussian proposals");
  bool include_visible = false, true_scale = false, every_iterate = false;
  long max_points = -1;
  app.add_flag("--every-iterate", every_iterate,
               "override: ours accepts from every iterate (absolute acceptance; needs --keep-fraction 0)");
  app.add_option("--max-points", max_points, "override: at most this many accepted points of ours (0 = no cap)");
  app.add_flag("--include-visible", include_visible, "override: add the observed points to ours");
  app.add_flag("--true-scale", true_scale,
               "diagnostic: ours and the paper's shape refinement un-scale by the true scale factors (what is left "
               "is the shape field's error)");
  bool occluded = false;
  eval_shapes::OccludedOptions occ;
  app.add_flag("--occluded", occluded, "evaluate on Bullet bin scenes by visible fraction instead (occluded.hpp)");
  app.add_option("--scenes", occ.scenes, "--occluded: number of scenes")->capture_default_str();
  app.add_option(
         "--estimator", occ.estimator,
         "--occluded: the estimator scored as ours (its uncertainty too): " + clutterest_app::estimator_help(false))
      ->capture_default_str();
  app.add_option("--difficulty", occ.difficulty, "--occluded: bin difficulty")
      ->check(CLI::IsMember({"easy", "normal", "hard", "challenging"}))
      ->capture_default_str();
  app.add_option("--pixel-rule", occ.pixel_rule, "--occluded: how the map combines the points of one pixel")
      ->check(CLI::IsMember({"max", "mean"}))
      ->capture_default_str();
  app.add_option("--sensor", occ.sensor, "--occluded: depth sensor, exact or realistic (docs/sensor.md)")
      ->check(CLI::IsMember({"exact", "realistic"}))
      ->capture_default_str();
  clutterest_app::add_depth_flags(app, occ.depth_filter, occ.depth_completion);
  app.add_option(
         "--fusion", occ.fusion,
         "--occluded: uncertainty fusion, Eq. (7) (radial-exp), the same with another lambda, or another policy")
      ->check(CLI::IsMember(eval_shapes::occluded_fusion_names()))
      ->capture_default_str();
  bool no_freeze = false;
  clutterest_app::add_physics_flag(app, no_freeze);
  bool no_support = false;
  app.add_flag("--no-support", no_support,
               "--occluded: completions keep their bottoms at the table (sensing/support.hpp)");
  app.add_option("--seen-tolerance", occ.seen_tolerance, "--occluded: map pixels within which a point counts as seen")
      ->check(CLI::Range(0, 49))
      ->capture_default_str();
  app.add_option("--point-errors", occ.point_errors_path,
                 "--occluded: write every completed point of ours (U_shape, distance to the nearest observed point "
                 "and to the true surface) as CSV");
  bool calibration = false;
  std::string png_path;
  int bins = 10;
  app.add_flag("--calibration", calibration,
               "measure the fields' calibration on the held-out views instead (calibration.hpp)");
  app.add_option("--png", png_path, "--calibration: write the reliability diagram here (PNG, through gnuplot)");
  app.add_option("--bins", bins, "--calibration: confidence bins of the reliability diagram")->capture_default_str();
  if (!clutterest_app::parse_args(app, argc, argv)) return 0;
  if (calibration) {
    try {
      CLUTTEREST_CHECK(!occluded, "--calibration and --occluded are separate modes");
      eval_shapes::CalibrationOptions c;
      c.views = views;
      if (seed_opt->count() > 0) c.seed = seed;
      c.profile = profile;
      c.model_path = clutterest_app::model_path(model_path, argv[0]);
      c.objects_dir = objects_dir;
      c.json_path = json_path;
      c.markdown_path = markdown_path;
      c.png_path = png_path;
      c.threads = threads;
      c.truth_points = truth_points;
      c.bins = bins;
      return eval_shapes::run_calibration(c);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "eval_shapes: %s\n", e.what());
      return 1;
    }
  }
  if (occluded) {
    try {
      occ.model_path = clutterest_app::model_path(model_path, argv[0]);
      occ.objects_dir = objects_dir;
      occ.json_path = json_path;
      occ.markdown_path = markdown_path;
      occ.threads = threads;
      occ.support = !no_support;
      occ.freeze_at_rest = !no_freeze;
      occ.truth_points = truth_points;
      if (seed_opt->count() > 0) occ.seed = seed;
      return eval_shapes::run_occluded(occ);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "eval_shapes: %s\n", e.what());
      return 1;
    }
  }
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  try {
    CLUTTEREST_CHECK(views > 0, "--views must be positive");
    CLUTTEREST_CHECK(truth_points > 0, "--truth-points must be positive");
    model_path = clutterest_app::model_path(model_path, argv[0]);
    const PrismGuidedModel model = load_prism_guided_model(model_path);
    const std::vector<ObjectModel> objects = objects_dir.empty() ? ycb_catalogue() : load_object_directory(objects_dir);
    PrismGuidedScaleEstimator<> scale_est{HyperSource(model.scale)};
    PrismGuidedShapeEstimator<HyperSource, Optimizer> shape_est{HyperSource(model.shape)};
    use_optimizer(shape_est.refiner.optimizer, optimizer);
    if (shape_lr > 0) set_learning_rate(shape_est.refiner.optimizer, shape_lr);
    if (jitter >= 0) shape_est.settings.jitter = jitter;
    if (keep_fraction >= 0) shape_est.settings.keep_fraction = keep_fraction;
    if (max_uncertainty > 0) shape_est.settings.max_uncertainty = max_uncertainty;
    if (iterations >= 0) shape_est.refiner.settings.iterations = iterations;
    if (proposals >= 0) shape_est.settings.prism_proposals = proposals;
    if (gaussian >= 0) shape_est.settings.gaussian_proposals = gaussian;
    if (include_visible) shape_est.settings.include_visible = true;
    if (every_iterate) shape_est.refiner.settings.keep = Keep::every_iteration;
    if (max_points >= 0) shape_est.settings.max_points = max_points;
    CLUTTEREST_CHECK(converged_step >= 0.0f, "--converged-step must be >= 0");
    shape_est.refiner.settings.converged_step = converged_step;
    const PrismGuidedScaleEstimator<> paper_scale = paper_scale_estimator(HyperSource(model.scale));
    PrismGuidedShapeEstimator<HyperSource, Optimizer> paper_shape =
        paper_shape_estimator<HyperSource, Optimizer>(HyperSource(model.shape));
    use_optimizer(paper_shape.refiner.optimizer, optimizer);
    paper_shape.refiner.settings.converged_step = converged_step;
    PaperRefinement seen_reading;
    seen_reading.add_observed = seen_reading.prism_scale = true;
    PrismGuidedShapeEstimator<HyperSource, Optimizer> seen_shape =
        paper_shape_estimator<HyperSource, Optimizer>(HyperSource(model.shape), seen_reading);
    use_optimizer(seen_shape.refiner.optimizer, optimizer);
    seen_shape.refiner.settings.converged_step = converged_step;
    PaperRefinement union_reading;
    union_reading.prism_scale = true;
    union_reading.max_points = shape_est.settings.prism_proposals;  // as the programs' union
    union_reading.proposals = union_proposals;
    UnionShapeEstimator<PrismGuidedShapeEstimator<HyperSource, Optimizer>,
                        PrismGuidedShapeEstimator<HyperSource, Optimizer>>
        union_shape(shape_est, paper_shape_estimator<HyperSource, Optimizer>(HyperSource(model.shape), union_reading));
    union_shape.second_min_uncertainty = 0.5f;  // as the programs' union (U only: no CD changes)
    union_shape.second.settings.subsample_voxel = union_voxel;
    use_optimizer(union_shape.second.refiner.optimizer, optimizer);
    union_shape.second.refiner.settings.converged_step = converged_step;
    const PrismScaleEstimator prism_scale;
    const PrismShapeEstimator prism_shape = make_prism_shape_estimator();
    const ViewSettings vs = ViewSettings::named(profile);
    std::vector<ViewResult> results(static_cast<std::size_t>(views));
    const auto t0 = std::chrono::steady_clock::now();
    std::atomic<int> done{0};
    parallel_for(results.size(), threads, [&](std::size_t i) {
      const std::uint64_t s = derive_seed(seed, i);
      const View v = sample_view(objects, vs, s);
      ViewResult& r = results[i];
      r.category = v.category;
      r.visible_fraction = v.visible_fraction;
      const Cloud truth = sample_surface(v.mesh, truth_points, derive_seed(s, 1));
      const KdTree truth_tree(truth);
      auto cd = [&](const Cloud& c) { return chamfer_distance(KdTree(c), truth_tree); };
      const ObjectFrame frame = object_frame(v.partial);
      const nn::Normalization n = normalize_object(v.partial, frame, {}).normalization;
      const Vec3 truth_factors = true_scale_factors(v.mesh, frame, n);
      const auto shape_scale = [&](ScaleEstimate e) {
        if (true_scale) e.factors = truth_factors;
        return e;
      };
      // ours
      const ScaleEstimate se = scale_est.estimate(v.partial, frame, derive_seed(s, 2));
      const ShapeEstimate sh = shape_est.estimate(v.partial, frame, shape_scale(se), derive_seed(s, 3));
      r.ours_fallback = sh.fallback;
      r.ours_iterations = static_cast<double>(sh.proposal_iterations);
      r.cd[0] = cd(sh.points);
      r.cd[1] = cd(v.partial);
      Image<std::uint8_t> m(v.mask.width, v.mask.height, 0);
      for (std::size_t k = 0; k < m.data.size(); ++k) m.data[k] = v.mask.data[k] == 1;
      r.cd[2] = cd(extruded_prism(v.depth, m, v.camera).points);
      const ScaleEstimate pe = prism_scale.estimate(v.partial, frame, derive_seed(s, 2));
      r.cd[3] = cd(prism_shape.estimate(v.partial, frame, pe, derive_seed(s, 3)).points);
      r.cd[4] = cd(sample_surface(v.mesh, truth_points, derive_seed(s, 4)));
      const ScaleEstimate ps = paper_scale.estimate(v.partial, frame, derive_seed(s, 2));
      const ShapeEstimate psh = paper_shape.estimate(v.partial, frame, shape_scale(ps), derive_seed(s, 3));
      r.paper_fallback = psh.fallback;
      r.paper_accepted = static_cast<long long>(psh.accepted);
      r.paper_iterations = static_cast<double>(psh.proposal_iterations);
      r.cd[5] = cd(psh.points);
      // paper_seen: the paper's refinement on ours' scale estimate (its prism_scale reading is ours'
      // scale estimator, same seed), plus the observed points
      const ShapeEstimate ssh = seen_shape.estimate(v.partial, frame, shape_scale(se), derive_seed(s, 3));
      r.paper_seen_fallback = ssh.fallback;
      r.cd[6] = cd(ssh.points);
      const ShapeEstimate ush = union_shape.estimate(v.partial, frame, shape_scale(se), derive_seed(s, 3));
      r.union_fallback = ush.fallback;
      r.cd[7] = cd(ush.points);
      r.scale_error_ours = scale_relative_error(se.factors, truth_factors);
      r.scale_error_prism = scale_relative_error(pe.factors, truth_factors);
      const int d = ++done;
      if (d % 20 == 0) std::fprintf(stderr, "\r%d/%d views", d, views);
    });
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "\r%d views in %.1f s\n", views, seconds);

    eval_shapes::report_held_out(results, {views, seed, profile, objects_dir, model_path, optimizer, converged_step,
                                           seconds, json_path, markdown_path});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eval_shapes: %s\n", e.what());
    return 1;
  }
  return 0;
}
}  // namespace

// Parse errors and anything that escapes: one line on stderr, non-zero exit (clutterest_app/cli.hpp).
int main(int argc, char** argv) { return clutterest_app::run_main(argc, argv, run); }
