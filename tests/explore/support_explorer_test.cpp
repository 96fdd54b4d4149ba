// The explorer with Settings::support: a box resting on another box gets its completion's bottom
// on that box, not walls down to the table (sensing/support.hpp).
#include "clutterest/explore/explorer.hpp"

#include <catch2/catch.hpp>

#include "clutterest/estimate/prism_guided.hpp"
#include "clutterest/geometry/chamfer.hpp"
#include "clutterest/geometry/sampling.hpp"
#include "clutterest/interaction/uncertainty_guided.hpp"
#include "clutterest/objects/primitives.hpp"
#include "clutterest/sensing/rasterizer.hpp"

using namespace clutterest;

namespace {
using PrismExplorer =
    InteractiveExplorer<PrismShapeEstimator, PrismScaleEstimator, RadialExpFusion, UncertaintyGuidedPush>;
}  // namespace

TEST_CASE("explorer: with the support on, a box on a box ends on that box, off, its walls reach the table",
          "[support]") {
  const TriangleMesh big =
      transformed(make_box(Vec3(0.20f, 0.20f, 0.10f)), pose_from_xyz_yaw(Vec3(0.0f, 0.0f, 0.05f), 0.0f));
  const TriangleMesh top =
      transformed(make_box(Vec3(0.08f, 0.06f, 0.05f)), pose_from_xyz_yaw(Vec3(0.02f, -0.01f, 0.125f), 0.0f));
  Observation obs;
  obs.camera = Camera::top_down();
  const RenderedFrame f = render(obs.camera, {big, top});
  obs.depth = f.depth;
  obs.mask = f.mask;
  const Cloud truth = sample_surface(top, 4096, 5);

  PrismExplorer ex;
  ex.shape = make_prism_shape_estimator();
  ex.settings.extend_hidden = false;
  auto completion_of_top = [&](bool support) {
    ex.settings.support.enabled = support;
    for (const ObjectEstimate& e : ex.estimate(obs, 0))
      if (e.instance == 2) return e.shape.points;
    FAIL("no estimate of the top box");
    return Cloud();
  };
  const Cloud off = completion_of_top(false), on = completion_of_top(true);
  REQUIRE(off.cols() > 100);
  REQUIRE(on.cols() == off.cols());                             // lifted, not removed
  CHECK(off.row(2).minCoeff() < 0.01f);                         // the prism's walls drop to the table
  CHECK(on.row(2).minCoeff() == Approx(0.10f).margin(0.003f));  // the bottom on the big box's top
  const double cd_off = chamfer_distance(off, truth).mean, cd_on = chamfer_distance(on, truth).mean;
  CHECK(cd_on < 0.5 * cd_off);
  // The big box itself rests on the table either way.
  ex.settings.support.enabled = true;
  for (const ObjectEstimate& e : ex.estimate(obs, 0))
    if (e.instance == 1) CHECK(e.shape.points.row(2).minCoeff() < 0.01f);
  ex.settings.support.coverage = 2.0f;
  CHECK_THROWS_WITH(ex.estimate(obs, 0), Catch::Contains("coverage"));
}
