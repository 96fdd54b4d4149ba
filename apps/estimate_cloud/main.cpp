// estimate_cloud: one partial cloud in, its completed shape out.
//
//   estimate_cloud INPUT.{ply,pcd} --out OUTPUT.ply [--model FILE] [--estimator learned|paper|prism]
//
// INPUT: the partial cloud of one object, world frame, metres, z up, table at z = 0 (as seen by a
// top-down camera). Writes a PLY of the completed shape with the per-point shape uncertainty
// U_shape as the vertex property "uncertainty", and prints the scale factors (metric extents in
// the object frame) and U_scale. Bad input ends with one line on stderr and exit status 1.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "clutterest/estimate/scale_estimator.hpp"
#include "clutterest/pcl/io.hpp"
#include "clutterest_app/cli.hpp"
#include "clutterest_app/default_model.hpp"
#include "clutterest_app/estimators.hpp"

using namespace clutterest;

namespace {
int run(int argc, char** argv) {
  std::string input, output, model_path, estimator = clutterest_app::default_estimator;
  std::uint64_t seed = 1;
  CLI::App app{"Estimate the scale and the full shape of one object from its partial cloud"};
  app.add_option("input", input, "partial cloud (.ply or .pcd), world frame, z up, table at z = 0")->required();
  app.add_option("--out", output, "output PLY: completed shape with per-point 'uncertainty'")->required();
  app.add_option("--model", model_path,
                 "model file (default: $CLUTTEREST_MODEL, else <prefix>/share/clutterest/models/"
                 "default.clt, else the source tree's models/default.clt)");
  app.add_option("--estimator", estimator, clutterest_app::estimator_help(false))
      ->check(CLI::IsMember(clutterest_app::estimator_names(false)));
  app.add_option("--seed", seed, "seed of the proposal sampling");
  if (!clutterest_app::parse_args(app, argc, argv)) return 0;
  try {
    CLUTTEREST_CHECK(std::filesystem::path(output).extension() == ".ply",
                     "--out must name a .ply file, got '" + output + "'");
    const Cloud partial = read_cloud(input);
    check_cloud(partial, "input cloud '" + input + "'", 10);
    CLUTTEREST_CHECK(partial.row(2).maxCoeff() > 0.0f, "input cloud '" + input +
                                                           "' lies entirely at or below the table (z <= 0); "
                                                           "expected world frame, metres, z up");
    const Vec3 extent = partial.rowwise().maxCoeff() - partial.rowwise().minCoeff();
    CLUTTEREST_CHECK(extent.maxCoeff() < 2.0f, "input cloud '" + input + "' spans " +
                                                   std::to_string(extent.maxCoeff()) +
                                                   " m; expected one object, in metres");
    const ObjectFrame frame = object_frame(partial);
    if (estimator != "prism") {
      const clutterest_app::DataLookup m = clutterest_app::locate_model(model_path, argv[0]);
      CLUTTEREST_CHECK(m.found(), m.error() + " (use --estimator prism to run without one)");
      model_path = m.path.string();
    }
    const clutterest_app::Estimators est = clutterest_app::Estimators::make(estimator, model_path);
    const ScaleEstimate scale = clutterest_app::AnyScale{est, nullptr}.estimate(partial, frame, seed);
    const ShapeEstimate shape =
        clutterest_app::AnyShape{est, nullptr}.estimate(partial, frame, scale, derive_seed(seed, 1));
    write_ply_with_scalars(output, shape.points, shape.uncertainty, "uncertainty");
    const Vec3 metres = metric_extents(scale, partial, frame);
    std::printf("estimator: %s\n", estimator.c_str());
    if (estimator != "prism") std::printf("model: %s\n", model_path.c_str());
    std::printf("points: %ld in, %ld out (%s)\n", static_cast<long>(partial.cols()),
                static_cast<long>(shape.points.cols()), output.c_str());
    std::printf("accepted proposals: %ld%s\n", static_cast<long>(shape.accepted),
                shape.fallback ? " (too few: the prism fallback was returned, U = 0.5)" : "");
    std::printf("scale factors (normalised): %.4f %.4f %.4f\n", scale.factors.x(), scale.factors.y(),
                scale.factors.z());
    std::printf("extents (m, object frame x y z): %.4f %.4f %.4f\n", metres.x(), metres.y(), metres.z());
    std::printf("scale uncertainty: %.4f\n", scale.uncertainty);
    std::printf("shape uncertainty: mean %.4f, max %.4f\n", shape.uncertainty.size() ? shape.uncertainty.mean() : 0.0f,
                shape.uncertainty.size() ? shape.uncertainty.maxCoeff() : 0.0f);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "estimate_cloud: %s\n", e.what());
    return 1;
  }
  return 0;
}
}  // namespace

// Parse errors and anything that escapes: one line on stderr, non-zero exit (clutterest_app/cli.hpp).
int main(int argc, char** argv) { return clutterest_app::run_main(argc, argv, run); }
