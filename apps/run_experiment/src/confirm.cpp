// The pre-registered confirmation (confirm.hpp).
#include "clutterest_experiment/confirm.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "clutterest/core/error.hpp"
#include "clutterest_app/json.hpp"
#include "clutterest_experiment/aggregate.hpp"
#include "clutterest_experiment/dose.hpp"
#include "clutterest_experiment/names.hpp"
#include "clutterest_experiment/tables.hpp"

namespace clutterest_experiment {

namespace {

constexpr std::uint64_t kBootstrapSeed = 20261221u;
constexpr int kResamples = 10000;

bool has(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

Protocol::Comparison comparison_of(const json& j, const std::string& what) {
  CLUTTEREST_CHECK(j.is_object() && j.contains("a") && j.contains("b"), "protocol: " + what + " needs \"a\" and \"b\"");
  Protocol::Comparison c;
  c.a = j.at("a").get<std::string>();
  c.b = j.at("b").get<std::string>();
  c.columns = j.value("columns", std::vector<std::string>{"pooled"});
  return c;
}

std::string mm(double m, int prec = 2) { return fmt(1e3 * m, prec); }
std::string iv_mm(const clutterest::Interval& iv) { return mm(iv.mean) + " [" + mm(iv.lo) + ", " + mm(iv.hi) + "]"; }
std::string pval(double p) {
  if (!std::isfinite(p)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, p < 1e-3 ? "%.1e" : "%.4f", p);
  return b;
}

}  // namespace

void Protocol::validate() const {
  CLUTTEREST_CHECK(!name.empty(), "protocol: needs a name");
  CLUTTEREST_CHECK(!parts.empty(), "protocol: needs at least one part {difficulty, scenes}");
  for (const Part& p : parts) {
    (void)difficulty_index(p.difficulty);
    CLUTTEREST_CHECK(p.scenes >= 1, "protocol: part '" + p.difficulty + "' needs scenes >= 1");
  }
  CLUTTEREST_CHECK(!methods.empty(), "protocol: needs methods");
  for (const auto& m : methods) (void)find_method(m);
  CLUTTEREST_CHECK(!budgets.empty(), "protocol: needs budgets");
  for (std::size_t i = 0; i < budgets.size(); ++i)
    CLUTTEREST_CHECK(budgets[i] >= 1 && (i == 0 || budgets[i] > budgets[i - 1]),
                     "protocol: budgets must be positive and ascending");
  CLUTTEREST_CHECK(per_object >= 1, "protocol: per_object must be >= 1");
  CLUTTEREST_CHECK(alpha > 0.0 && alpha < 1.0, "protocol: alpha must be in (0, 1)");
  CLUTTEREST_CHECK(std::find(budgets.begin(), budgets.end(), primary_k) != budgets.end(),
                   "protocol: primary_k must be one of the budgets");
  auto known = [&](const std::string& m) { return m == "baseline" || has(methods, m); };
  std::vector<Comparison> all = secondary;
  all.push_back(primary);
  for (const Comparison& c : all) {
    CLUTTEREST_CHECK(known(c.a) && known(c.b), "protocol: comparison " + c.a + " - " + c.b + " uses a method not run");
    for (const auto& col : c.columns)
      CLUTTEREST_CHECK(col == "pooled" ||
                           std::any_of(parts.begin(), parts.end(), [&](const Part& p) { return p.difficulty == col; }),
                       "protocol: column '" + col + "' is neither pooled nor a part");
  }
  CLUTTEREST_CHECK(best.empty() == reference.empty(), "protocol: best and reference go together");
  CLUTTEREST_CHECK(best.empty() || (known(best) && known(reference)),
                   "protocol: best and reference must be methods it runs");
  if (dose) {
    CLUTTEREST_CHECK(known(dose->a) && known(dose->b),
                     "protocol: dose " + dose->a + " - " + dose->b + " uses a method not run");
    CLUTTEREST_CHECK(std::find(budgets.begin(), budgets.end(), dose->k) != budgets.end(),
                     "protocol: dose k must be one of the budgets");
    CLUTTEREST_CHECK(dose->levels.size() >= 2, "protocol: dose needs at least two levels");
    for (const auto& l : dose->levels)
      CLUTTEREST_CHECK(std::any_of(parts.begin(), parts.end(), [&](const Part& q) { return q.difficulty == l; }),
                       "protocol: dose level '" + l + "' is not a part");
  }
}

SweepSettings Protocol::sweep(const Part& part, const SweepSettings& base) const {
  SweepSettings s = base;
  s.difficulties = {part.difficulty};
  s.scenes = part.scenes;
  s.methods = methods;
  s.thresholds = {0.0f};  // no object is ever certain: only the budgets end a run
  s.total = budgets.back();
  s.per_object = per_object;
  s.seed = seed;
  s.estimator = estimator;
  return s;
}

Protocol read_protocol(const std::string& path) {
  const json j = clutterest_app::read_json_file(path);
  CLUTTEREST_CHECK(j.is_object(), "protocol '" + path + "': not a JSON object");
  Protocol p;
  try {
    p.name = j.at("name").get<std::string>();
    p.seed = j.at("seed").get<std::uint64_t>();
    for (const auto& part : j.at("parts"))
      p.parts.push_back({part.at("difficulty").get<std::string>(), part.at("scenes").get<int>()});
    p.methods = j.at("methods").get<std::vector<std::string>>();
    p.budgets = j.at("budgets").get<std::vector<int>>();
    p.per_object = j.value("per_object", 2);
    p.estimator = j.value("estimator", std::string("learned"));
    p.model_digest = j.value("model_digest", std::string());
    p.alpha = j.value("alpha", 0.05);
    p.primary = comparison_of(j.at("primary"), "primary");
    p.primary.columns = {"pooled"};
    p.primary_k = j.at("primary_k").get<int>();
    p.best = j.value("best", std::string());
    p.reference = j.value("reference", std::string());
    p.best_reduction = j.value("best_reduction", 0.25);
    p.hard_reduction = j.value("hard_reduction", 0.55);
    p.hard_motions = j.value("hard_motions", 6.3);
    for (const auto& c : j.value("secondary", json::array())) p.secondary.push_back(comparison_of(c, "secondary"));
    if (j.contains("dose")) {
      const json& dj = j.at("dose");
      const Protocol::Comparison c = comparison_of(dj, "dose");
      p.dose = Protocol::Dose{c.a, c.b, dj.at("k").get<int>(), dj.at("levels").get<std::vector<std::string>>()};
    }
  } catch (const json::exception& e) {
    throw clutterest::Error("protocol '" + path + "': " + e.what());
  }
  p.validate();
  return p;
}

std::vector<PairedTest> paired_tests(const SweepData& d, const std::string& column, const std::string& a,
                                     const std::string& b, const std::vector<int>& ks, double alpha) {
  CLUTTEREST_CHECK(!d.thresholds.empty(), "paired_tests: the sweep has no threshold");
  const float t0 = d.thresholds.front();
  std::vector<std::string> diffs;
  if (column == "pooled")
    diffs = difficulties_in(d);
  else
    diffs = {column};
  std::vector<PairedTest> out;
  std::vector<std::vector<clutterest::SceneSum>> all_a, all_b;  // per budget, per scene
  for (const int k : ks) {
    PairedTest t;
    t.a = a, t.b = b, t.column = column, t.k = k;
    std::vector<clutterest::SceneSum> sa, sb;
    std::vector<double> per_scene;
    double ma = 0.0, mb = 0.0;
    for (const auto& diff : diffs) {
      if (!d.episodes.count(diff)) continue;
      for (const auto& [scene, eps] : d.episodes.at(diff)) {
        const std::optional<PairedScene> p = paired_scene(eps, a, b, t0, k);
        if (!p) continue;
        sa.push_back(p->sa);
        sb.push_back(p->sb);
        ma += p->oa.motions, mb += p->ob.motions;
        if (sa.back().count > 0.0 && sb.back().count > 0.0)
          per_scene.push_back(sa.back().sum / sa.back().count - sb.back().sum / sb.back().count);
      }
    }
    t.scenes = sa.size();
    t.diff = clutterest::bootstrap_paired_difference(sa, sb, kBootstrapSeed, kResamples);
    t.cd_b = clutterest::detail::pooled(sb, nullptr);
    t.cd_a = t.diff.mean + t.cd_b;
    t.motions_a = sa.empty() ? std::nan("") : ma / static_cast<double>(sa.size());
    t.motions_b = sb.empty() ? std::nan("") : mb / static_cast<double>(sb.size());
    t.wilcoxon = clutterest::wilcoxon_signed_rank(per_scene);
    out.push_back(t);
    all_a.push_back(std::move(sa));
    all_b.push_back(std::move(sb));
  }
  // Holm over the budgets: adjusted p-values, and each budget's interval at the level its rank is
  // tested at (1 - alpha / (m - rank)).
  std::vector<double> ps;
  for (const PairedTest& t : out) ps.push_back(t.wilcoxon.p);
  const std::vector<double> adj = clutterest::holm(ps);
  std::vector<std::size_t> order(out.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    const double px = std::isnan(ps[x]) ? 2.0 : ps[x], py = std::isnan(ps[y]) ? 2.0 : ps[y];
    return px < py;
  });
  for (std::size_t r = 0; r < order.size(); ++r) {
    const std::size_t i = order[r];
    out[i].p_holm = adj[i];
    out[i].holm_level = 1.0 - alpha / static_cast<double>(out.size() - r);
    out[i].holm_diff =
        clutterest::bootstrap_paired_difference(all_a[i], all_b[i], kBootstrapSeed, kResamples, out[i].holm_level);
  }
  return out;
}

Confirmation confirmation_report(const SweepData& d, const Protocol& p) {
  Confirmation c;
  const std::vector<int>& ks = p.budgets;
  auto at_k = [](const std::vector<PairedTest>& v, int k) -> const PairedTest& {
    for (const PairedTest& t : v)
      if (t.k == k) return t;
    throw clutterest::Error("confirmation: no test at k = " + std::to_string(k));
  };
  const std::vector<PairedTest> primary = paired_tests(d, "pooled", p.primary.a, p.primary.b, ks, p.alpha);
  const PairedTest& prim = at_k(primary, p.primary_k);
  const bool has_best = !p.best.empty();
  const bool has_ch = has_best && d.episodes.count("challenging") > 0;
  const bool has_hard = has_best && d.episodes.count("hard") > 0;
  const std::vector<PairedTest> best =
      has_ch ? paired_tests(d, "challenging", p.best, p.reference, ks, p.alpha) : std::vector<PairedTest>{};
  const std::vector<PairedTest> hard =
      has_hard ? paired_tests(d, "hard", p.best, "baseline", ks, p.alpha) : std::vector<PairedTest>{};

  struct Target {
    std::string what;
    bool met = false;
    std::string measured;
  };
  std::vector<Target> targets;
  targets.push_back({"primary: " + p.primary.a + " - " + p.primary.b + " at k = " + std::to_string(p.primary_k) +
                         ", pooled: the Holm-corrected interval excludes zero (below it)",
                     prim.scenes > 0 && prim.holm_diff.hi < 0.0,
                     iv_mm(prim.holm_diff) + " mm at " + fmt(100.0 * prim.holm_level, 2) +
                         " %, Wilcoxon p = " + pval(prim.wilcoxon.p) + ", Holm p = " + pval(prim.p_holm) + ", " +
                         std::to_string(prim.scenes) + " scenes"});
  if (!best.empty()) {
    const PairedTest& b = at_k(best, p.primary_k);
    targets.push_back({p.best + ": >= " + pct(p.best_reduction, 0) + " lower CD than " + p.reference + " at k = " +
                           std::to_string(p.primary_k) + " on challenging scenes, Holm-corrected interval below zero",
                       b.reduction() >= p.best_reduction && b.holm_diff.hi < 0.0,
                       pct(b.reduction(), 1) + " lower, " + iv_mm(b.holm_diff) + " mm"});
  }
  if (!hard.empty()) {
    const PairedTest* h = nullptr;  // the largest budget whose mean motions stay within the bound
    for (const PairedTest& t : hard)
      if (t.motions_a <= p.hard_motions + 1e-9) h = &t;
    targets.push_back({p.best + " on hard scenes at <= " + fmt(p.hard_motions, 1) +
                           " motions: >= " + pct(p.hard_reduction, 0) + " lower CD than no interaction",
                       h && h->reduction() >= p.hard_reduction,
                       h ? pct(h->reduction(), 1) + " lower at k = " + std::to_string(h->k) + " (" +
                               fmt(h->motions_a, 2) + " motions)"
                         : std::string("no budget within the motions")});
  }
  std::optional<DoseResponse> dose;
  if (p.dose) {
    dose = dose_response(d, p.dose->a, p.dose->b, p.dose->k, p.dose->levels, kBootstrapSeed, kResamples);
    targets.push_back({"dose-response: the slope of " + p.dose->a + " - " + p.dose->b + " at k = " +
                           std::to_string(p.dose->k) + " on occlusion is below zero, its 95 % interval too",
                       dose->slope.hi < 0.0,
                       fmt(dose->slope.mean, 2) + " [" + fmt(dose->slope.lo, 2) + ", " + fmt(dose->slope.hi, 2) +
                           "] mm per unit occlusion, " + std::to_string(dose->occlusion.size()) + " scenes"});
  }
  c.all_met = std::all_of(targets.begin(), targets.end(), [](const Target& t) { return t.met; });

  std::ostringstream o;
  o << "# Confirmation " << p.name << "\n\n";
  o << (c.all_met ? "**Every target met.**\n\n" : "**Not every target was met:**\n\n");
  for (const Target& t : targets)
    o << "- " << (t.met ? "met" : "**MISSED**") << ": " << t.what << " (" << t.measured << ")\n";
  o << "\nRun once, as registered: seed " << p.seed << ", ";
  for (std::size_t i = 0; i < p.parts.size(); ++i)
    o << (i ? ", " : "") << p.parts[i].scenes << " " << p.parts[i].difficulty << " scenes";
  o << "; methods";
  for (const auto& m : p.methods) o << ' ' << m;
  o << "; budgets k =";
  for (const int k : ks) o << ' ' << k;
  o << " (stop rule off), " << p.per_object << " pushes per object; estimator " << p.estimator
    << ". CD is the mean distance (mm) pooled over the evaluated objects; A - B < 0: A leaves less "
       "error. Intervals: percentile bootstrap over scenes ("
    << kResamples
    << " resamples); p: Wilcoxon "
       "signed-rank (exact, two-sided) on the per-scene differences; Holm over the budgets of each comparison.\n\n";
  json tests = json::array();
  auto table = [&](const std::string& title, const std::vector<PairedTest>& v) {
    o << "### " << title
      << "\n\n| k | scenes | A (mm) | B (mm) | A - B (mm), 95 % | A - B at the Holm level | "
         "reduction | motions A / B | W+ | p | Holm p |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const PairedTest& t : v) {
      o << "| " << t.k << " | " << t.scenes << " | " << mm(t.cd_a) << " | " << mm(t.cd_b) << " | " << iv_mm(t.diff)
        << " | " << iv_mm(t.holm_diff) << " (" << fmt(100.0 * t.holm_level, 2) << " %) | " << pct(t.reduction(), 1)
        << " | " << fmt(t.motions_a, 2) << " / " << fmt(t.motions_b, 2) << " | " << fmt(t.wilcoxon.w_plus, 1) << " | "
        << pval(t.wilcoxon.p) << " | " << pval(t.p_holm) << " |\n";
      tests.push_back(
          {{"a", t.a},
           {"b", t.b},
           {"column", t.column},
           {"k", t.k},
           {"scenes", t.scenes},
           {"cd_a", number_or_null(t.cd_a)},
           {"cd_b", number_or_null(t.cd_b)},
           {"diff",
            {{"mean", number_or_null(t.diff.mean)},
             {"lo", number_or_null(t.diff.lo)},
             {"hi", number_or_null(t.diff.hi)}}},
           {"holm_diff",
            {{"level", t.holm_level}, {"lo", number_or_null(t.holm_diff.lo)}, {"hi", number_or_null(t.holm_diff.hi)}}},
           {"reduction", number_or_null(t.reduction())},
           {"motions_a", number_or_null(t.motions_a)},
           {"motions_b", number_or_null(t.motions_b)},
           {"wilcoxon_n", t.wilcoxon.n},
           {"w_plus", number_or_null(t.wilcoxon.w_plus)},
           {"p", number_or_null(t.wilcoxon.p)},
           {"p_holm", number_or_null(t.p_holm)}});
    }
    o << '\n';
  };
  table("Primary: " + p.primary.a + " - " + p.primary.b + ", pooled", primary);
  if (!best.empty()) table(p.best + " - " + p.reference + ", challenging", best);
  if (!hard.empty()) table(p.best + " - baseline (no interaction), hard", hard);
  for (const Protocol::Comparison& s : p.secondary)
    for (const auto& col : s.columns)
      table("Secondary: " + s.a + " - " + s.b + ", " + col, paired_tests(d, col, s.a, s.b, ks, p.alpha));
  json dj = nullptr;
  if (dose) {
    o << dose_markdown(*dose);
    json levels = json::array();
    for (const auto& lv : dose->levels)
      levels.push_back({{"difficulty", lv.difficulty},
                        {"scenes", lv.scenes},
                        {"occlusion", number_or_null(lv.occlusion)},
                        {"cd_b", number_or_null(lv.cd_b)},
                        {"diff",
                         {{"mean", number_or_null(lv.diff.mean)},
                          {"lo", number_or_null(lv.diff.lo)},
                          {"hi", number_or_null(lv.diff.hi)}}}});
    dj = {{"a", dose->a},
          {"b", dose->b},
          {"k", dose->k},
          {"levels", levels},
          {"slope_mm",
           {{"mean", number_or_null(dose->slope.mean)},
            {"lo", number_or_null(dose->slope.lo)},
            {"hi", number_or_null(dose->slope.hi)}}},
          {"intercept_mm", number_or_null(dose->fit.intercept)},
          {"occlusion", dose->occlusion},
          {"diff_mm", dose->diff_mm}};
  }
  for (const auto& w : d.warnings) o << "warning: " << w << "\n";

  json tj = json::array();
  for (const Target& t : targets) tj.push_back({{"target", t.what}, {"met", t.met}, {"measured", t.measured}});
  c.report = {{"name", p.name}, {"seed", p.seed}, {"all_met", c.all_met}, {"targets", tj}, {"tests", tests}};
  if (dose) c.report["dose"] = dj;
  c.markdown = o.str();
  return c;
}

}  // namespace clutterest_experiment
