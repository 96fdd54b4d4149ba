#include "clutterest/estimate/prism_guided.hpp"

#include "calibration.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <vector>

#include "clutterest/core/parallel.hpp"
#include "clutterest/estimate/model_io.hpp"
#include "clutterest/eval/calibration.hpp"
#include "clutterest/eval/metrics.hpp"
#include "clutterest/geometry/mesh_distance.hpp"
#include "clutterest/geometry/sampling.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest/train/examples.hpp"
#include "clutterest/train/views.hpp"
#include "clutterest_app/atomic_file.hpp"
#include "clutterest_app/json.hpp"
#include "clutterest_app/obj_loader.hpp"
#include "markdown.hpp"

namespace eval_shapes {

using namespace clutterest;
using clutterest_app::json;

namespace {

constexpr std::array<float, 5> kOffsetsMm = {0.0f, 1.0f, 2.0f, 5.0f, 10.0f};
constexpr int kSets = 4;  // shape training queries, refined (paper), refined (ours), scale queries
constexpr const char* kSetNames[kSets] = {"shape_training_queries", "shape_refined_paper", "shape_refined_ours",
                                          "scale_training_queries"};
constexpr const char* kSetLabels[kSets] = {"shape field, training queries", "shape field, refined (paper)",
                                           "shape field, refined (ours)", "scale field, training queries"};

struct ViewCalibration {
  std::string category;
  std::vector<ReliabilityAccumulator> sets;
  std::array<double, kOffsetsMm.size()> conf_sum{}, above_sum{};
  std::array<std::int64_t, kOffsetsMm.size()> count{};
  Eigen::Index accepted_every = 0, accepted_final = 0;
  bool fallback_every = false, fallback_final = false;
  double cd_ours = 0.0, cd_every = 0.0, cd_final = 0.0;
};

json reliability_json(const Reliability& r) {
  json bins = json::array();
  for (const ReliabilityBin& b : r.bins)
    bins.push_back({{"lo", b.lo},
                    {"hi", b.hi},
                    {"count", b.count},
                    {"mean_confidence", b.mean_confidence},
                    {"positive_rate", b.positive_rate}});
  return {{"count", r.count},
          {"ece", r.ece},
          {"mce", r.mce},
          {"brier", r.brier},
          {"mean_confidence", r.mean_confidence},
          {"positive_rate", r.positive_rate},
          {"bins", bins}};
}

/// The reliability diagram: one curve per set, the diagonal, through gnuplot (pngcairo).
void write_diagram(const std::string& png, const std::array<Reliability, kSets>& rel) {
  const std::filesystem::path p(png);
  const std::string dat = (p.parent_path() / (p.stem().string() + ".dat")).string();
  std::ostringstream d;
  for (int k = 0; k < kSets; ++k) {
    d << "# " << kSetLabels[k] << "\n";
    for (const ReliabilityBin& b : rel[static_cast<std::size_t>(k)].bins)
      if (b.count > 0) d << b.mean_confidence << ' ' << b.positive_rate << ' ' << b.count << '\n';
    d << "\n\n";
  }
  clutterest_app::write_text_atomic(dat, d.str());
  std::ostringstream gp;
  gp << "set terminal pngcairo size 760,640 font 'DejaVu Sans,11'\n"
     << "set output '" << png << "'\n"
     << "set title 'Reliability of the learned fields (held-out views)'\n"
     << "set xlabel 'confidence g (bin mean)'\nset ylabel 'fraction positive'\n"
     << "set xrange [0:1]\nset yrange [0:1]\nset size square\nset grid\nset key top left box opaque\n"
     << "plot x title 'calibrated' lc rgb '#888888' dt 2";
  const char* colours[kSets] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  for (int k = 0; k < kSets; ++k) {
    char t[160];
    std::snprintf(t, sizeof(t), "%s, ECE %.3f", kSetLabels[k], rel[static_cast<std::size_t>(k)].ece);
    gp << ", '" << dat << "' index " << k << " using 1:2 with linespoints pt 7 lw 2 lc rgb '" << colours[k]
       << "' title '" << t << "'";
  }
  gp << "\n";
  const std::string script = (p.parent_path() / (p.stem().string() + ".gp")).string();
  clutterest_app::write_text_atomic(script, gp.str());
  const std::string cmd = "gnuplot '" + script + "'";
  const int rc = std::system(cmd.c_str());
  CLUTTEREST_CHECK(rc == 0, "gnuplot failed (exit " + std::to_string(rc) + ") drawing " + png + "; the data are in " +
                                dat + " (install gnuplot-nox, scripts/install-deps)");
}

std::string fmt(const char* f, double x) {
  char b[64];
  std::snprintf(b, sizeof(b), f, x);
  return b;
}

}  // namespace

int run_calibration(const CalibrationOptions& o) {
  CLUTTEREST_CHECK(o.views > 0, "--views must be positive");
  CLUTTEREST_CHECK(o.truth_points > 0, "--truth-points must be positive");
  CLUTTEREST_CHECK(o.bins >= 2 && o.bins <= 100, "--bins must be in [2, 100]");
  const PrismGuidedModel model = load_prism_guided_model(o.model_path);
  const HyperSource shape_src(std::make_shared<const nn::HyperNetwork>(model.shape));
  const HyperSource scale_src(std::make_shared<const nn::HyperNetwork>(model.scale));
  const std::vector<ObjectModel> objects =
      o.objects_dir.empty() ? ycb_catalogue() : load_object_directory(o.objects_dir);
  const PrismGuidedScaleEstimator<> ours_scale{scale_src};
  const PrismGuidedShapeEstimator<> ours_shape{shape_src};
  PaperRefinement final_reading;
  final_reading.keep = Keep::final;
  const PrismGuidedScaleEstimator<> paper_scale = paper_scale_estimator(scale_src);
  const PrismGuidedShapeEstimator<> paper_every = paper_shape_estimator(shape_src);
  const PrismGuidedShapeEstimator<> paper_final = paper_shape_estimator(shape_src, final_reading);
  // The model's own label shell (train_model records it; older models: 0.005 normalised).
  ExampleSettings ex;
  const std::string units = model.file.meta("train_shell_units", "normalised");
  CLUTTEREST_CHECK(units == "normalised" || units == "metres",
                   "model '" + o.model_path + "': unknown train_shell_units '" + units + "'");
  const bool metres = units == "metres";
  const std::string shell_text = model.file.meta("train_shell", "0.005");
  ex.shape_queries.surface_threshold = std::stof(shell_text);
  CLUTTEREST_CHECK(ex.shape_queries.surface_threshold > 0.0f,
                   "model '" + o.model_path + "': train_shell must be positive, got " + shell_text);
  ex.shell_units = metres ? ShellUnits::metres : ShellUnits::normalised;
  const float shell = ex.shape_queries.surface_threshold;
  const ViewSettings vs = ViewSettings::named(o.profile);

  std::vector<ViewCalibration> res(static_cast<std::size_t>(o.views));
  const auto t0 = std::chrono::steady_clock::now();
  parallel_for(res.size(), o.threads, [&](std::size_t i) {
    const std::uint64_t s = derive_seed(o.seed, i);  // the held-out evaluation's views
    const View v = sample_view(objects, vs, s);
    ViewCalibration& r = res[i];
    r.category = v.category;
    r.sets.assign(kSets, ReliabilityAccumulator(o.bins));
    const ObjectFrame frame = object_frame(v.partial);
    const Cloud truth = sample_surface(v.mesh, o.truth_points, derive_seed(s, 1));
    const KdTree truth_tree(truth);
    auto cd = [&](const Cloud& c) { return chamfer_distance(KdTree(c), truth_tree).mean; };
    Scalars g;

    // Ours: the field the shipped estimator refines on; its accepted proposals.
    const ScaleEstimate se = ours_scale.estimate(v.partial, frame, derive_seed(s, 2));
    const auto field = ours_shape.field(v.partial, frame, se, derive_seed(s, 3));
    const ShapeEstimate sh = ours_shape.estimate(v.partial, frame, se, derive_seed(s, 3));
    r.cd_ours = cd(sh.points);
    // Confidence on and off the true surface (world offsets along the outward normal).
    const SurfaceSamples ss = sample_surface_with_normals(v.mesh, o.surface_samples, derive_seed(s, 5));
    const MeshDistanceGrid world_grid(v.mesh, std::max(0.012f, 2.0f * shell));
    for (std::size_t k = 0; k < kOffsetsMm.size(); ++k) {
      const float d = 0.001f * kOffsetsMm[k];
      Cloud p = ss.points + d * ss.normals;
      Eigen::Index m = 0;
      for (Eigen::Index j = 0; j < p.cols(); ++j)
        if (d == 0.0f || world_grid.distance(p.col(j)) >= 0.8f * d) p.col(m++) = p.col(j);
      p.conservativeResize(3, m);
      if (m == 0) continue;
      field.implicit.evaluate(field.to_field(p), g);
      for (Eigen::Index j = 0; j < m; ++j) {
        r.conf_sum[k] += g[j];
        r.above_sum[k] += g[j] > 0.8f ? 1.0 : 0.0;
      }
      r.count[k] += m;
    }
    // Ours' refined, accepted proposals labelled by the shell in the field's frame.
    {
      TriangleMesh mf = v.mesh;
      mf.vertices = field.to_field(v.mesh.vertices);
      const MeshDistanceGrid grid(mf, 2.0f * shell);
      if (!sh.fallback) {
        const Cloud w = sh.points.leftCols(sh.accepted);
        const Cloud q = field.to_field(w);
        for (Eigen::Index j = 0; j < q.cols(); ++j) {
          const float d = metres ? world_grid.distance(w.col(j)) : grid.distance(q.col(j));
          r.sets[2].add(std::clamp(1.0 - sh.uncertainty[j], 0.0, 1.0), d <= shell ? 1.0 : 0.0);
        }
      }
    }
    // The trainer's queries on this view (held out: never trained on).
    const PreparedView pv =
        prepare_view(v.partial, v.mesh, v.object, v.category, v.deformation, v.pose, ex, derive_seed(s, 6));
    {
      const TrainingExample e = shape_example(pv, objects, ex, derive_seed(s, 7));
      shape_src.implicit_for(e.input).evaluate(e.queries, g);
      for (Eigen::Index j = 0; j < g.size(); ++j) r.sets[0].add(std::clamp<double>(g[j], 0.0, 1.0), e.labels[j]);
      const TrainingExample se2 = scale_example(pv, ex, derive_seed(s, 8));
      scale_src.implicit_for(se2.input).evaluate(se2.queries, g);
      for (Eigen::Index j = 0; j < g.size(); ++j) r.sets[3].add(std::clamp<double>(g[j], 0.0, 1.0), se2.labels[j]);
    }
    // The paper's refinement: its scale, Gaussian proposals refined at lr 0.1, every final
    // proposal labelled; and both readings' accepted counts and CDs.
    const ScaleEstimate ps = paper_scale.estimate(v.partial, frame, derive_seed(s, 2));
    {
      const auto pf = paper_final.field(v.partial, frame, ps, derive_seed(s, 3));
      TriangleMesh mf = v.mesh;
      mf.vertices = pf.to_field(v.mesh.vertices);
      const MeshDistanceGrid grid(mf, 2.0f * shell);
      Cloud x(3, o.refined_proposals);
      Rng rng(derive_seed(s, 9));
      for (Eigen::Index j = 0; j < x.cols(); ++j)
        for (int a = 0; a < 3; ++a) x(a, j) = static_cast<float>(rng.normal(0.0, 0.3));
      const RefineResult rr = paper_final.refiner.refine_from(pf.implicit, std::move(x));
      const Cloud w = pf.field_to_world(rr.proposals);
      for (Eigen::Index j = 0; j < rr.proposals.cols(); ++j) {
        const float d = metres ? world_grid.distance(w.col(j)) : grid.distance(rr.proposals.col(j));
        r.sets[1].add(std::clamp<double>(rr.confidence[j], 0.0, 1.0), d <= shell ? 1.0 : 0.0);
      }
    }
    const ShapeEstimate pe = paper_every.estimate(v.partial, frame, ps, derive_seed(s, 3));
    const ShapeEstimate pl = paper_final.estimate(v.partial, frame, ps, derive_seed(s, 3));
    r.accepted_every = pe.accepted;
    r.accepted_final = pl.accepted;
    r.fallback_every = pe.fallback;
    r.fallback_final = pl.fallback;
    r.cd_every = cd(pe.points);
    r.cd_final = cd(pl.points);
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Merge in view order (the same result for any thread count).
  std::array<ReliabilityAccumulator, kSets> acc{ReliabilityAccumulator(o.bins), ReliabilityAccumulator(o.bins),
                                                ReliabilityAccumulator(o.bins), ReliabilityAccumulator(o.bins)};
  std::array<double, kOffsetsMm.size()> conf{}, above{};
  std::array<std::int64_t, kOffsetsMm.size()> cnt{};
  std::vector<Eigen::Index> every, fin;
  double cd_ours = 0.0, cd_every = 0.0, cd_final = 0.0;
  int fb_every = 0, fb_final = 0, pass_every = 0, pass_final = 0;
  const Eigen::Index min_pass = paper_every.settings.min_accepted;
  json per_view = json::array();
  for (const ViewCalibration& r : res) {
    for (int k = 0; k < kSets; ++k) acc[static_cast<std::size_t>(k)].merge(r.sets[static_cast<std::size_t>(k)]);
    for (std::size_t k = 0; k < kOffsetsMm.size(); ++k)
      conf[k] += r.conf_sum[k], above[k] += r.above_sum[k], cnt[k] += r.count[k];
    every.push_back(r.accepted_every);
    fin.push_back(r.accepted_final);
    cd_ours += r.cd_ours, cd_every += r.cd_every, cd_final += r.cd_final;
    fb_every += r.fallback_every, fb_final += r.fallback_final;
    pass_every += r.accepted_every >= min_pass, pass_final += r.accepted_final >= min_pass;
    per_view.push_back({{"category", r.category},
                        {"accepted_paper", r.accepted_every},
                        {"accepted_paper_final", r.accepted_final},
                        {"surface_confidence", r.count[0] ? r.conf_sum[0] / static_cast<double>(r.count[0]) : 0.0},
                        {"cd_ours", r.cd_ours},
                        {"cd_paper", r.cd_every},
                        {"cd_paper_final", r.cd_final}});
  }
  const double n = static_cast<double>(o.views);
  auto median = [](std::vector<Eigen::Index> v) {
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 ? static_cast<double>(v[m]) : 0.5 * static_cast<double>(v[m - 1] + v[m]);
  };
  std::array<Reliability, kSets> rel;
  for (int k = 0; k < kSets; ++k) rel[static_cast<std::size_t>(k)] = acc[static_cast<std::size_t>(k)].result();

  json j;
  j["views"] = o.views;
  j["seed"] = o.seed;
  j["profile"] = o.profile;
  j["objects"] = o.objects_dir.empty() ? "catalogue" : o.objects_dir;
  j["model"] = o.model_path;
  j["shell"] = shell;
  j["shell_units"] = units;
  j["bins"] = o.bins;
  for (int k = 0; k < kSets; ++k) j["reliability"][kSetNames[k]] = reliability_json(rel[static_cast<std::size_t>(k)]);
  json prof = json::array();
  for (std::size_t k = 0; k < kOffsetsMm.size(); ++k)
    prof.push_back({{"offset_mm", kOffsetsMm[k]},
                    {"points", cnt[k]},
                    {"mean_confidence", cnt[k] ? conf[k] / static_cast<double>(cnt[k]) : 0.0},
                    {"share_above_0.8", cnt[k] ? above[k] / static_cast<double>(cnt[k]) : 0.0}});
  j["surface_profile"] = prof;
  j["passing"] = {{"min_accepted", min_pass},
                  {"paper",
                   {{"median", median(every)},
                    {"views_passing", pass_every},
                    {"fallback_views", fb_every},
                    {"cd_mean", cd_every / n}}},
                  {"paper_final",
                   {{"median", median(fin)},
                    {"views_passing", pass_final},
                    {"fallback_views", fb_final},
                    {"cd_mean", cd_final / n}}},
                  {"ours_cd_mean", cd_ours / n}};
  j["per_view"] = per_view;
  j["seconds"] = seconds;
  if (!o.json_path.empty()) clutterest_app::write_text_atomic(o.json_path, j.dump(2) + "\n");
  if (!o.png_path.empty()) write_diagram(o.png_path, rel);

  std::ostringstream md;
  md << "Held-out views: " << o.views << " (seed " << o.seed << ", profile " << o.profile << ", "
     << (o.objects_dir.empty() ? std::string("catalogue") : o.objects_dir) << "), model `"
     << std::filesystem::path(o.model_path).filename().string() << "`, label shell " << shell
     << (metres ? " m on the object" : " (un-scaled normalised units)") << ", " << o.bins << " bins.\n\n";
  md << "| queries | count | mean g | positive | ECE | MCE | Brier |\n|---|---:|---:|---:|---:|---:|---:|\n";
  for (int k = 0; k < kSets; ++k) {
    const Reliability& r = rel[static_cast<std::size_t>(k)];
    md << "| " << kSetLabels[k] << " | " << r.count << " | " << fmt("%.3f", r.mean_confidence) << " | "
       << fmt("%.3f", r.positive_rate) << " | " << fmt("%.3f", r.ece) << " | " << fmt("%.3f", r.mce) << " | "
       << fmt("%.3f", r.brier) << " |\n";
  }
  md << "\nConfidence of the shape field (ours' input and scale) against the true surface, offsets along "
        "the outward normal:\n\n| offset (mm) | points | mean g | share g > 0.8 |\n|---:|---:|---:|---:|\n";
  for (std::size_t k = 0; k < kOffsetsMm.size(); ++k)
    md << "| " << kOffsetsMm[k] << " | " << cnt[k] << " | "
       << fmt("%.3f", cnt[k] ? conf[k] / static_cast<double>(cnt[k]) : 0.0) << " | "
       << fmt("%.3f", cnt[k] ? above[k] / static_cast<double>(cnt[k]) : 0.0) << " |\n";
  md << "\nThe paper's refinement (16384 Gaussian proposals, Adam lr 0.1, 20 iterations, kept when 1 - g < 0.2):\n\n"
        "| reading | median passing | views with >= "
     << min_pass << " | fallback views | CD (mm) |\n|---|---:|---:|---:|---:|\n"
     << "| every iterate (`paper`) | " << median(every) << " | " << pass_every << " of " << o.views << " | " << fb_every
     << " | " << fmt("%.2f", 1000.0 * cd_every / n) << " |\n"
     << "| final iterate (`paper-final`) | " << median(fin) << " | " << pass_final << " of " << o.views << " | "
     << fb_final << " | " << fmt("%.2f", 1000.0 * cd_final / n) << " |\n"
     << "\nOurs (the prism-guided estimator) on the same views: " << fmt("%.2f", 1000.0 * cd_ours / n) << " mm. "
     << fmt("%.0f", seconds) << " s.\n";
  std::printf("%s", md.str().c_str());
  if (!o.markdown_path.empty()) write_markdown_section(o.markdown_path, md.str(), "eval_shapes_calibration");
  return 0;
}

}  // namespace eval_shapes
