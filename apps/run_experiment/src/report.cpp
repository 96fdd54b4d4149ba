// The report of a sweep (report.hpp).
#include "clutterest_experiment/report.hpp"

#include <filesystem>

#include "clutterest_app/atomic_file.hpp"
#include "clutterest_experiment/plots.hpp"
#include "clutterest_experiment/results.hpp"
#include "clutterest_experiment/tables.hpp"

namespace clutterest_experiment {

namespace fs = std::filesystem;

Report write_report(const std::string& out, const SweepData& d, const std::vector<std::string>& wanted, bool plots) {
  if (plots) (void)plot_scripts_dir();  // before anything is written
  Report rep;
  const int total = d.config.at("run").at("total").get<int>();
  const std::vector<std::string> methods = methods_in(d, wanted);
  rep.rows = aggregate(d, methods, total);
  const std::vector<CurvePoint> curve = tradeoff(d, methods, total);
  rep.warnings = d.warnings;
  fs::create_directories(out);
  clutterest_app::write_text_atomic((fs::path(out) / "results.json").string(),
                                    rows_json(d, rep.rows, total).dump(2) + "\n");
  clutterest_app::write_text_atomic((fs::path(out) / "uncertainty.json").string(), uncertainty_json(d).dump(2) + "\n");
  clutterest_app::write_text_atomic((fs::path(out) / "scenes.csv").string(), scenes_csv(d, methods, total));
  clutterest_app::write_text_atomic((fs::path(out) / "objects.csv").string(), objects_csv(d, methods, total));
  clutterest_app::write_text_atomic((fs::path(out) / "tradeoff.csv").string(), tradeoff_csv(curve));
  rep.markdown = tables_markdown(d, rep.rows, methods, total, curve);
  clutterest_app::write_text_atomic((fs::path(out) / "tables.md").string(), rep.markdown);
  if (plots) rep.pngs = write_plots(out, d, rep.rows, methods, curve, total, rep.warnings);
  return rep;
}

}  // namespace clutterest_experiment
