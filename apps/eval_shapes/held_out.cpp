#include "held_out.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "clutterest/eval/metrics.hpp"
#include "clutterest_app/atomic_file.hpp"
#include "clutterest_app/json.hpp"
#include "markdown.hpp"

namespace eval_shapes {

using namespace clutterest;
using clutterest_app::json;

void report_held_out(const std::vector<ViewResult>& results, const HeldOutRun& run) {
  const int views = run.views;
  const std::uint64_t seed = run.seed;
  const std::string &profile = run.profile, &objects_dir = run.objects_dir, &model_path = run.model_path;
  const float converged_step = run.converged_step;
  const double seconds = run.seconds;
  const std::string &json_path = run.json_path, &markdown_path = run.markdown_path;
  ChamferStats stats[kNumMethods];
  double se_ours = 0.0, se_prism = 0.0;
  std::map<std::string, int> counts;
  for (const ViewResult& r : results) {
    for (int k = 0; k < kNumMethods; ++k) stats[k].add(r.category, r.cd[k]);
    se_ours += r.scale_error_ours;
    se_prism += r.scale_error_prism;
    ++counts[r.category];
  }
  se_ours /= views;
  se_prism /= views;

  json j;
  j["views"] = views;
  j["seed"] = seed;
  j["profile"] = profile;
  j["objects"] = objects_dir.empty() ? "catalogue" : objects_dir;
  j["model"] = model_path;
  for (int k = 0; k < kNumMethods; ++k) {
    json mj;
    mj["cd_mean"] = stats[k].all.mean();
    mj["cd_sq_mean"] = stats[k].all.mean_sq();
    for (const auto& [cat, sum] : stats[k].per_category)
      mj["per_category"][cat] = {{"cd_mean", sum.mean()}, {"cd_sq_mean", sum.mean_sq()}, {"views", sum.n}};
    j["methods"][kMethods[k]] = mj;
  }
  for (const ViewResult& r : results) {  // for paired comparisons of two runs on the same seed
    json pv;
    pv["category"] = r.category;
    pv["visible_fraction"] = r.visible_fraction;
    for (int k = 0; k < kNumMethods; ++k) {
      pv[kMethods[k]] = r.cd[k].mean;
      pv["directed"][kMethods[k]] = {r.cd[k].mean_a_to_b, r.cd[k].mean_b_to_a};  // estimate -> truth, truth -> estimate
    }
    pv["scale_rel_error"] = r.scale_error_ours;
    pv["ours_fallback"] = r.ours_fallback;
    pv["paper_fallback"] = r.paper_fallback;
    pv["paper_seen_fallback"] = r.paper_seen_fallback;
    pv["union_fallback"] = r.union_fallback;
    pv["paper_accepted"] = r.paper_accepted;
    j["per_view"].push_back(pv);
  }
  const auto fallbacks = [&](bool ViewResult::*f) {
    return std::count_if(results.begin(), results.end(), [&](const ViewResult& r) { return r.*f; });
  };
  j["fallback_views"] = {{"ours", fallbacks(&ViewResult::ours_fallback)},
                         {"paper", fallbacks(&ViewResult::paper_fallback)},
                         {"paper_seen", fallbacks(&ViewResult::paper_seen_fallback)},
                         {"union", fallbacks(&ViewResult::union_fallback)}};
  double it_ours = 0.0, it_paper = 0.0;
  for (const ViewResult& r : results) it_ours += r.ours_iterations, it_paper += r.paper_iterations;
  j["converged_step"] = converged_step;
  j["optimizer"] = run.optimizer;
  j["proposal_iterations_per_view"] = {{"ours", it_ours / views}, {"paper", it_paper / views}};
  j["scale_rel_error"] = se_ours;
  j["scale_rel_error_prism"] = se_prism;
  j["seconds"] = seconds;
  if (!json_path.empty()) clutterest_app::write_text_atomic(json_path, j.dump(2) + "\n");

  std::ostringstream md;
  md << "Held-out views: " << views << " (seed " << seed << ", "
     << (objects_dir.empty() ? std::string("catalogue") : objects_dir) << "), model `"
     << std::filesystem::path(model_path).filename().string() << "`. Mean Chamfer distance in mm"
     << " (0.5 (d_AB + d_BA)); CD^2 in mm^2.\n\n";
  md << "| category | views |";
  for (const char* name : kMethods) md << " " << name << " |";
  md << "\n|---|---:|";
  for (int k = 0; k < kNumMethods; ++k) md << "---:|";
  md << "\n";
  for (const auto& [cat, n] : counts) {
    md << "| " << cat << " | " << n << " |";
    for (int k = 0; k < kNumMethods; ++k) md << " " << mm(stats[k].per_category[cat].mean()) << " |";
    md << "\n";
  }
  md << "| **all** | " << views << " |";
  for (int k = 0; k < kNumMethods; ++k) md << " **" << mm(stats[k].all.mean()) << "** |";
  md << "\n| CD^2 (mm^2) | |";
  for (int k = 0; k < kNumMethods; ++k) {
    char b[32];
    std::snprintf(b, sizeof(b), "%.2f", 1e6 * stats[k].all.mean_sq());
    md << " " << b << " |";
  }
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "\n\nOurs / visible = %.2f, ours / extruded = %.2f, prism_implicit / extruded = %.2f. "
                "Scale factors, mean relative error: ours %.1f %%, prism extents %.1f %%.\n",
                stats[0].all.mean() / stats[1].all.mean(), stats[0].all.mean() / stats[2].all.mean(),
                stats[3].all.mean() / stats[2].all.mean(), 100 * se_ours, 100 * se_prism);
  md << buf;
  md << "Views where the estimator accepted too few proposals and returned its prism fallback: ours "
     << fallbacks(&ViewResult::ours_fallback) << ", paper " << fallbacks(&ViewResult::paper_fallback) << ", paper_seen "
     << fallbacks(&ViewResult::paper_seen_fallback) << ", union " << fallbacks(&ViewResult::union_fallback) << " of "
     << views << ".\n";
  std::snprintf(buf, sizeof(buf), "Proposal-iterations per view (gradient evaluations): ours %.0f, paper %.0f%s.\n",
                it_ours / views, it_paper / views, converged_step > 0.0f ? " (convergence skipping on)" : "");
  md << buf;
  std::printf("%s", md.str().c_str());
  if (!markdown_path.empty()) write_markdown_section(markdown_path, md.str());
}

}  // namespace eval_shapes
