#include "clutterest_experiment/advantage.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "clutterest_experiment/aggregate.hpp"
#include "clutterest_experiment/names.hpp"
#include "clutterest_experiment/tables.hpp"

namespace clutterest_experiment {

namespace {

// The cells: [target][aim], target 0 = Eq. (8), 1 = random; aim 0 = Eq. (9), 1 = Fig. 4, 2 = random.
const char* const kCells[2][3] = {{"guided", "guided-fig4", "guided-random-aim"},
                                  {"random-target", "random-target-fig4", "random-target-random-aim"}};
const char* const kAims[3] = {"Eq. (9)", "Fig. 4", "random aim"};

bool ran(const std::vector<std::string>& methods, const std::string& m) {
  return std::find(methods.begin(), methods.end(), m) != methods.end();
}

}  // namespace

PushEffects push_effects(const SweepData& d, const std::string& method, const std::string& column, float threshold,
                         int total) {
  PushEffects e;
  for (const auto& diff : pooled_of(column)) {
    if (!d.episodes.count(diff)) continue;
    for (const auto& [scene, eps] : d.episodes.at(diff)) {
      const EpisodeRecord* rec = record_of(eps, method, threshold);
      if (!rec) continue;
      const int stop = scene_outcome(*rec, method, threshold, total).stop;
      for (int j = 0; j < stop && j + 1 < static_cast<int>(rec->steps.size()); ++j) {
        const StepRecord& s = rec->steps[static_cast<std::size_t>(j)];
        const StepRecord& next = rec->steps[static_cast<std::size_t>(j + 1)];
        if (!s.push) continue;
        ++e.pushes;
        e.executed += s.status == "executed";
        e.moved += std::max(s.moved, 0);
        e.shift += s.shift;
        e.shifted += s.shift > 0.0f;
        e.mean_tied += s.mean_ties > 0;
        e.max_ties += s.max_ties;
        e.min_ties += s.min_ties;
        if (s.target < 0) continue;
        const ObjectStep& a = s.objects[static_cast<std::size_t>(s.target)];
        const ObjectStep& b = next.objects[static_cast<std::size_t>(s.target)];
        if (b.off_table || !std::isfinite(a.visible_fraction) || !std::isfinite(b.visible_fraction) ||
            !std::isfinite(a.cd) || !std::isfinite(b.cd))
          continue;
        ++e.targeted;
        e.visible_before += a.visible_fraction;
        e.visible_after += b.visible_fraction;
        e.cd_before += a.cd;
        e.cd_after += b.cd;
      }
    }
  }
  return e;
}

std::string advantage_markdown(const SweepData& d, const std::vector<std::string>& all, int total) {
  std::ostringstream o;
  for (const std::string suffix : {"", "-memory"}) {
    int cells = 0;
    for (const auto& row : kCells)
      for (const char* c : row) cells += ran(all, c + suffix);
    if (cells < 2) continue;
    const float t = d.thresholds.front();
    auto cell = [&](const std::string& col, const std::string& a, const std::string& b, int k) {
      return paired_cell(d, all, col, a.c_str(), b.c_str(), t, k);
    };
    std::vector<std::string> diffs;
    for (const auto& [diff, scenes] : d.episodes) diffs.push_back(diff);
    std::vector<int> ks;
    for (int k = 2; k < total; k += 2) ks.push_back(k);
    if (total > 0) ks.push_back(total);
    o << "### Where the advantage comes from" << (suffix.empty() ? "" : " (with memory)")
      << ": the target by Eq. (8) or at random, crossed with the aim by Eq. (9), its Fig. 4 reading or at random\n\n"
         "Paired CD (mm) of A minus B after a total budget of k pushes (threshold "
      << thr(t)
      << "), 95 % bootstrap interval over scenes. Target effect: Eq. (8) target minus a random "
         "order of the same targets, at the same aim; aim effect: Eq. (9) (or Fig. 4) aim minus a random "
         "aim on the same target rule. Negative: the uncertainty helps there.\n\n";
    std::vector<std::pair<std::string, std::string>> pairs;
    for (int a = 0; a < 3; ++a) pairs.emplace_back(kCells[0][a] + suffix, kCells[1][a] + suffix);  // target effects
    for (int r = 0; r < 2; ++r)
      for (int a = 0; a < 2; ++a) pairs.emplace_back(kCells[r][a] + suffix, kCells[r][2] + suffix);  // aim effects
    pairs.emplace_back("guided" + suffix, "random" + suffix);  // the claim, beside its parts
    o << "| Scenes | k |";
    for (const auto& [a, b] : pairs) o << ' ' << a << " - " << b << " |";
    o << "\n|---|---|";
    for (std::size_t i = 0; i < pairs.size(); ++i) o << "---|";
    o << '\n';
    for (const auto& c : paired_columns(diffs))
      for (int k : ks) {
        o << "| " << c << " | " << k << " |";
        for (const auto& [a, b] : pairs) o << ' ' << cell(c, a, b, k) << " |";
        o << '\n';
      }
    o << "\nWhat the pushes did (all difficulties, every push before the budget of " << total
      << "): the target's visible fraction and CD (mm) just before and just after its push (targets still on the "
         "table), objects moved (> 5 mm or 5 degrees) per push, the checker's shift of the start, and the ties: pushes "
         "whose target tied at Eq. (8)'s maximum, and the footprint pixels at the target's maximum and minimum "
         "(Eq. (9) takes the first in scan order).\n\n"
         "| Method | Target | Aim | Pushes | executed | target visible | target CD | moved | shifted | shift (mm) | "
         "Eq. (8) tied | pixels at max | at min |\n"
         "|---|---|---|---:|---:|---|---|---:|---:|---:|---:|---:|---:|\n";
    std::vector<std::string> rows;
    for (int r = 0; r < 2; ++r)
      for (int a = 0; a < 3; ++a) rows.push_back(kCells[r][a] + suffix);
    rows.push_back("guided-exposure-aim" + suffix);  // ours: the Eq. (8) target, ExposurePush's aim
    rows.push_back("random" + suffix);
    for (const std::string& m : rows) {
      if (!ran(all, m)) continue;
      PushEffects e;
      for (const auto& diff : diffs) {  // every difficulty once (not "pooled", which repeats the bins)
        const PushEffects x = push_effects(d, m, diff, t, total);
        e.pushes += x.pushes, e.executed += x.executed, e.targeted += x.targeted;
        e.visible_before += x.visible_before, e.visible_after += x.visible_after;
        e.cd_before += x.cd_before, e.cd_after += x.cd_after, e.moved += x.moved, e.shift += x.shift;
        e.shifted += x.shifted, e.mean_tied += x.mean_tied, e.max_ties += x.max_ties, e.min_ties += x.min_ties;
      }
      const double n = e.pushes > 0 ? e.pushes : std::nan(""), nt = e.targeted > 0 ? e.targeted : std::nan("");
      std::string target = "random", aim = "random (RandomPush)";
      for (int r = 0; r < 2; ++r)
        for (int a = 0; a < 3; ++a)
          if (m == kCells[r][a] + suffix) target = r == 0 ? "Eq. (8)" : "random", aim = kAims[a];
      if (m == "guided-exposure-aim" + suffix) target = "Eq. (8)", aim = "exposure (ours)";
      o << "| " << m << " | " << target << " | " << aim << " | " << e.pushes << " | " << pct(e.executed / n, 0) << " | "
        << fmt(e.visible_before / nt, 2) << " -> " << fmt(e.visible_after / nt, 2) << " | "
        << fmt(1e3 * e.cd_before / nt, 2) << " -> " << fmt(1e3 * e.cd_after / nt, 2) << " | " << fmt(e.moved / n, 1)
        << " | " << pct(e.shifted / n, 0) << " | " << fmt(1e3 * e.shift / n, 1) << " | " << pct(e.mean_tied / n, 0)
        << " | " << fmt(e.max_ties / n, 1) << " | " << fmt(e.min_ties / n, 1) << " |\n";
    }
    o << '\n';
  }
  return o.str();
}

}  // namespace clutterest_experiment
