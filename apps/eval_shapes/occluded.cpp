// eval_shapes --occluded (occluded.hpp).
#include "occluded.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "clutterest/core/choice.hpp"
#include "clutterest/estimate/network_input.hpp"
#include "clutterest/eval/occlusion.hpp"
#include "clutterest/eval/rank_statistics.hpp"
#include "clutterest/explore/explorer.hpp"
#include "clutterest/geometry/chamfer.hpp"
#include "clutterest/geometry/mesh_distance.hpp"
#include "clutterest/sensing/depth_processing.hpp"
#include "clutterest/sensing/view_prism.hpp"
#include "clutterest/train/examples.hpp"
#include "clutterest/geometry/sampling.hpp"
#include "clutterest/interaction/random_push.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest_app/atomic_file.hpp"
#include "clutterest_app/estimators.hpp"
#include "clutterest_app/json.hpp"
#include "clutterest_app/obj_loader.hpp"
#include "clutterest_app/policies.hpp"
#include "clutterest_bullet/bullet_world.hpp"
#include "markdown.hpp"

namespace eval_shapes {
namespace {

using namespace clutterest;
using clutterest_app::json;
using Explorer =
    InteractiveExplorer<clutterest_app::AnyShape, clutterest_app::AnyScale, clutterest_app::Fusion, RandomPush>;

constexpr int kOccludedMethods = 7;
const std::array<const char*, kOccludedMethods> kNames = {"ours",     "paper",   "prism_implicit", "ours_no_hidden",
                                                          "extruded", "visible", "oracle"};
constexpr int kBins = 3;
const std::array<const char*, kBins> kBinNames = {">= 0.9", "0.5-0.9", "< 0.5"};
int bin_of(double visible) { return visible >= 0.9 ? 0 : (visible >= 0.5 ? 1 : 2); }

struct Sample {
  double visible = 0.0;
  std::array<double, kOccludedMethods> cd{};
  double uncertainty = 0.0;  // ours
  double rim_fraction = 0.0;
  double u_shape_median = 0.0, u_scale = 0.0;  // ours: of the completed points, and the scale's
  double scale_error = 0.0;                    // ours: max over the axes of |ln(estimated / true scale factor)|
  double scale_iou = 0.0;  // ours: IoU of the estimated and true scaled boxes (Eq. 2's label: >= 0.75)
  int scene = 0, object = 0;
  bool ours_fallback = false, paper_fallback = false;  // the estimator returned its prism fallback
};

std::string f2(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", x);
  return std::isfinite(x) ? b : "-";
}

}  // namespace

std::vector<std::string> occluded_fusion_names() { return clutterest_app::fusion_flags(); }

int run_occluded(const OccludedOptions& o) {
  using namespace clutterest::bullet;
  CLUTTEREST_CHECK(o.scenes > 0, "--scenes must be positive");
  CLUTTEREST_CHECK(o.truth_points > 0, "--truth-points must be positive");
  CLUTTEREST_CHECK(!o.model_path.empty(), "no model given and no default model found (models/default.clt)");
  const std::vector<ObjectModel> models =
      o.objects_dir.empty() ? ycb_catalogue() : load_object_directory(o.objects_dir);
  const auto names = clutterest_app::estimator_names(false);
  CLUTTEREST_CHECK(std::find(names.begin(), names.end(), o.estimator) != names.end(),
                   "--estimator: unknown estimator '" + o.estimator + "'");
  const clutterest_app::Estimators learned = clutterest_app::Estimators::make(o.estimator, o.model_path);
  const clutterest_app::Estimators paper = clutterest_app::Estimators::make("paper", o.model_path);
  const clutterest_app::Estimators prism = clutterest_app::Estimators::make("prism", "");
  const std::array<clutterest_app::Estimators, 4> est = {learned, paper, prism, learned};
  const ClutterSettings clutter = ClutterSettings::for_difficulty(o.difficulty);
  const clutterest_app::Fusion fusion = clutterest_app::make_fusion(o.fusion);  // Eq. (7), a preset or another policy

  std::vector<Sample> samples;
  std::size_t unseen = 0;
  // scene, object, visible fraction, U_shape, distance to the nearest observed point of the object
  // and to the true surface (mm; the latter capped at kCap), one row per completed point of ours.
  constexpr float kCap = 0.05f;
  std::ostringstream points_csv;
  points_csv << "scene,object,visible,u_shape,d_observed_mm,d_true_mm\n";
  const auto t0 = std::chrono::steady_clock::now();
  BulletWorld::Settings ws;
  ws.sensor = clutterest::bullet::sensor_by_name(o.sensor);
  ws.physics.freeze_at_rest = o.freeze_at_rest;
  BulletWorld world(ws);
  // The frame as the loop sees it (run_experiment's depth_processing): the estimators read the
  // processed frame; the visible fractions come from the renderer's own masks.
  const clutterest::DepthProcessing processing =
      clutterest::DepthProcessing::for_sensor(o.sensor != "exact", o.depth_filter, o.depth_completion);
  for (int k = 0; k < o.scenes; ++k) {
    const std::uint64_t seed = derive_seed(o.seed, static_cast<std::uint64_t>(k));
    world.generate(models, clutter, seed);
    const Observation raw = world.observe();
    Observation obs = raw;
    processing.apply(obs);
    std::vector<TriangleMesh> meshes = world.world_meshes();
    for (int i = 0; i < world.num_objects(); ++i)
      if (world.off_table(i)) meshes[static_cast<std::size_t>(i)] = TriangleMesh{};
    const std::vector<double> vis = visible_fractions(raw.camera, meshes, raw.mask);
    // Every method's estimates by object index (mask id - 1), and ours' uncertainty.
    std::array<std::vector<const ObjectEstimate*>, 4> by_object;
    std::array<ExplorationStep, 4> steps;
    for (int m = 0; m < 4; ++m) {
      Explorer ex;
      ex.fusion = fusion;
      ex.shape.est = ex.scale.est = est[static_cast<std::size_t>(m)];
      ex.settings.seed = derive_seed(seed, 1);
      ex.settings.threads = o.threads;
      ex.settings.extend_hidden = m != 3;
      ex.settings.map.pixel = o.pixel_rule == "mean" ? PixelRule::mean : PixelRule::max;
      ex.settings.map.seen_tolerance = o.seen_tolerance;
      ex.settings.support.enabled = o.support;
      steps[static_cast<std::size_t>(m)] = ex.perceive(obs, 0);
      auto& b = by_object[static_cast<std::size_t>(m)];
      b.assign(meshes.size(), nullptr);
      for (const ObjectEstimate& e : steps[static_cast<std::size_t>(m)].estimates)
        if (e.instance >= 1 && static_cast<std::size_t>(e.instance) <= meshes.size())
          b[static_cast<std::size_t>(e.instance - 1)] = &e;
    }
    const std::vector<float> u = steps[0].object_uncertainty;
    for (std::size_t i = 0; i < meshes.size(); ++i) {
      if (meshes[i].num_faces() == 0 || !std::isfinite(vis[i])) continue;
      const ObjectEstimate* ours = by_object[0][i];
      if (!ours) {
        ++unseen;  // hidden completely (or too few pixels): no estimate to score
        continue;
      }
      Sample s;
      s.visible = vis[i];
      const std::uint64_t ts = derive_seed(seed, 1000 + i);
      const KdTree truth(sample_surface(meshes[i], o.truth_points, derive_seed(ts, 0)));
      auto cd = [&](const Cloud& c) { return chamfer_distance(KdTree(c), truth, o.threads).mean; };
      for (int m = 0; m < 4; ++m) {
        const ObjectEstimate* e = by_object[static_cast<std::size_t>(m)][i];
        s.cd[static_cast<std::size_t>(m)] = e && e->shape.points.cols() > 0 ? cd(e->shape.points) : std::nan("");
      }
      Image<std::uint8_t> mask(obs.mask.width, obs.mask.height, 0);
      for (std::size_t p = 0; p < mask.data.size(); ++p) mask.data[p] = obs.mask.data[p] == ours->instance;
      s.cd[4] = cd(extruded_prism(obs.depth, mask, obs.camera).points);
      s.cd[5] = cd(ours->partial);
      s.cd[6] = cd(sample_surface(meshes[i], o.truth_points, derive_seed(ts, 1)));
      const std::size_t e = static_cast<std::size_t>(ours - steps[0].estimates.data());
      s.uncertainty = u[e];
      s.rim_fraction = hidden_extent(obs, ours->instance).rim_fraction();
      s.u_shape_median = median(std::vector<double>(ours->shape.uncertainty.data(),
                                                    ours->shape.uncertainty.data() + ours->shape.uncertainty.size()));
      s.u_scale = ours->scale.uncertainty;
      {  // the true factors in the normalisation the held-out evaluation un-scales by (main.cpp)
        const nn::Normalization nz = normalize_object(ours->partial, ours->frame, {}).normalization;
        const Vec3 truth = true_scale_factors(meshes[i], ours->frame, nz);
        s.scale_error = (ours->scale.factors.array() / truth.array()).log().abs().maxCoeff();
        s.scale_iou = scaled_iou(ours->scale.factors, truth);
      }
      s.ours_fallback = ours->shape.fallback;
      s.paper_fallback = by_object[1][i] && by_object[1][i]->shape.fallback;
      s.scene = k;
      s.object = static_cast<int>(i);
      samples.push_back(s);
      if (!o.point_errors_path.empty() && ours->shape.points.cols() > 0 && ours->partial.cols() > 0) {
        const MeshDistanceGrid surface(meshes[i], kCap);
        const std::vector<Neighbor> near = KdTree(ours->partial).nearest_neighbors(ours->shape.points, o.threads);
        char row[160];
        for (Eigen::Index p = 0; p < ours->shape.points.cols(); ++p) {
          const float d = std::min(surface.distance(ours->shape.points.col(p)), kCap);
          std::snprintf(row, sizeof row, "%d,%zu,%.4f,%.5f,%.3f,%.3f\n", k, i, vis[i],
                        static_cast<double>(ours->shape.uncertainty[p]),
                        1e3 * static_cast<double>(near[static_cast<std::size_t>(p)].distance()),
                        1e3 * static_cast<double>(d));
          points_csv << row;
        }
      }
    }
    std::fprintf(stderr, "\rscene %d/%d", k + 1, o.scenes);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "\r%d scenes, %zu objects in %.1f s\n", o.scenes, samples.size(), seconds);

  // CD per bin and method.
  std::array<std::array<double, kOccludedMethods>, kBins + 1> sum{};
  std::array<std::array<int, kOccludedMethods>, kBins + 1> n{};
  std::vector<double> u, cd_ours, u_visible, u_scale, scale_error;
  std::vector<bool> occluded;
  for (const Sample& s : samples) {
    for (int m = 0; m < kOccludedMethods; ++m) {
      if (!std::isfinite(s.cd[static_cast<std::size_t>(m)])) continue;
      for (int b : {bin_of(s.visible), kBins}) {
        sum[static_cast<std::size_t>(b)][static_cast<std::size_t>(m)] += s.cd[static_cast<std::size_t>(m)];
        ++n[static_cast<std::size_t>(b)][static_cast<std::size_t>(m)];
      }
    }
    u.push_back(s.uncertainty);
    cd_ours.push_back(s.cd[0]);
    u_scale.push_back(s.u_scale);
    scale_error.push_back(s.scale_error);
    occluded.push_back(s.visible < 0.5);
    if (s.visible >= 0.9) u_visible.push_back(s.uncertainty);
  }
  auto mean = [&](int b, int m) {
    const int c = n[static_cast<std::size_t>(b)][static_cast<std::size_t>(m)];
    return c ? sum[static_cast<std::size_t>(b)][static_cast<std::size_t>(m)] / c : std::nan("");
  };
  const double rho = spearman(u, cd_ours), roc = auroc(u, occluded), med = median(u_visible);

  json j;
  j["scenes"] = o.scenes;
  j["seed"] = o.seed;
  j["difficulty"] = o.difficulty;
  j["objects"] = samples.size();
  j["unseen"] = unseen;
  j["model"] = o.model_path;
  j["estimator"] = o.estimator;
  j["pixel_rule"] = o.pixel_rule;
  j["seen_tolerance"] = o.seen_tolerance;
  j["support"] = o.support;
  j["physics"] = o.freeze_at_rest ? "freeze" : "islands";
  j["sensor"] = o.sensor;
  j["fusion"] = {{"name", o.fusion}};
  fusion.visit([&](const auto& f) {
    if constexpr (requires { f.settings.lambda; }) j["fusion"]["lambda"] = f.settings.lambda;
  });
  j["depth_processing"] = {{"filter", processing.filter ? processing.filter->radius : 0},
                           {"completion", processing.completion.has_value()}};
  for (int b = 0; b <= kBins; ++b) {
    const std::string name = b < kBins ? kBinNames[static_cast<std::size_t>(b)] : "all";
    for (int m = 0; m < kOccludedMethods; ++m)
      j["by_visibility"][name][kNames[static_cast<std::size_t>(m)]] = {
          {"cd_mean", clutterest_app::number_or_null(mean(b, m))},
          {"objects", n[static_cast<std::size_t>(b)][static_cast<std::size_t>(m)]}};
  }
  j["uncertainty"] = {{"spearman_cd", clutterest_app::number_or_null(rho)},
                      {"auroc_occluded", clutterest_app::number_or_null(roc)},
                      {"median_visible", clutterest_app::number_or_null(med)},
                      {"occluded", std::count(occluded.begin(), occluded.end(), true)},
                      {"visible", u_visible.size()},
                      // U_scale alone (Eq. 4), against ours' CD and against the scale's own error
                      {"spearman_u_scale_cd", clutterest_app::number_or_null(spearman(u_scale, cd_ours))},
                      {"spearman_u_scale_scale_error", clutterest_app::number_or_null(spearman(u_scale, scale_error))}};
  j["seconds"] = seconds;
  const auto fallbacks = [&](bool Sample::*f) {
    return std::count_if(samples.begin(), samples.end(), [&](const Sample& x) { return x.*f; });
  };
  j["fallback_objects"] = {{"ours", fallbacks(&Sample::ours_fallback)}, {"paper", fallbacks(&Sample::paper_fallback)}};
  for (const Sample& s : samples) {
    json cd;
    for (int m = 0; m < kOccludedMethods; ++m)
      cd[kNames[static_cast<std::size_t>(m)]] = clutterest_app::number_or_null(s.cd[static_cast<std::size_t>(m)]);
    j["per_object"].push_back({{"scene", s.scene},
                               {"object", s.object},
                               {"visible_fraction", s.visible},
                               {"rim_fraction", s.rim_fraction},
                               {"uncertainty", s.uncertainty},
                               {"u_shape_median", s.u_shape_median},
                               {"u_scale", s.u_scale},
                               {"scale_error", s.scale_error},
                               {"scale_iou", s.scale_iou},
                               {"cd", cd}});
  }
  if (!o.json_path.empty()) clutterest_app::write_text_atomic(o.json_path, j.dump(2) + "\n");
  if (!o.point_errors_path.empty()) clutterest_app::write_text_atomic(o.point_errors_path, points_csv.str());

  std::ostringstream md;
  md << "Bin scenes: " << o.scenes << " " << o.difficulty << " scenes (seed " << o.seed << "), " << samples.size()
     << " objects estimated at the first view (" << unseen << " unseen). Mean Chamfer distance in mm by visible "
     << "fraction.\n\n| visible | objects |";
  for (const char* name : kNames) md << " " << name << " |";
  md << "\n|---|---:|";
  for (int m = 0; m < kOccludedMethods; ++m) md << "---:|";
  md << "\n";
  for (int b = 0; b <= kBins; ++b) {
    md << "| " << (b < kBins ? kBinNames[static_cast<std::size_t>(b)] : "**all**") << " | "
       << n[static_cast<std::size_t>(b)][6] << " |";
    for (int m = 0; m < kOccludedMethods; ++m) md << " " << mm(mean(b, m)) << " |";
    md << "\n";
  }
  md << "\nUncertainty (ours, per object, the map's mean): Spearman's rho against CD " << f2(rho)
     << ", AUROC for visible < 0.5 " << f2(roc) << ", median of objects >= 0.9 visible " << f2(med) << ".\n"
     << "Objects where the estimator accepted too few proposals and returned its prism fallback: ours "
     << fallbacks(&Sample::ours_fallback) << ", paper " << fallbacks(&Sample::paper_fallback) << " of "
     << samples.size() << ".\n";
  std::printf("%s", md.str().c_str());
  if (!o.markdown_path.empty()) write_markdown_section(o.markdown_path, md.str(), "eval_shapes_occluded");
  return 0;
}

}  // namespace eval_shapes
