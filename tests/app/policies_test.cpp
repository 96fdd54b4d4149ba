#include "clutterest_app/policies.hpp"

#include "clutterest_app/estimators.hpp"

#include <catch2/catch.hpp>

#include "../interaction/test_scene.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/fcl/push_feasibility.hpp"
#include "clutterest_test/paths.hpp"

using namespace clutterest;
using namespace clutterest_app;

TEST_CASE("policies: the flags make the named policies", "[app][policies]") {
  CHECK(make_strategy("none").holds<NoPush>());
  const Strategy fig4 = make_strategy("guided-fig4");
  REQUIRE(fig4.holds<UncertaintyGuidedPush>());
  CHECK(fig4.get<UncertaintyGuidedPush>().settings.reading == UncertaintyGuidedPush::Reading::figure4);
  CHECK(make_strategy("guided").get<UncertaintyGuidedPush>().settings.reading ==
        UncertaintyGuidedPush::Reading::equations);
  const Checker shapes = make_checker("fcl-shapes");
  REQUIRE(shapes.first.holds<FclCheck>());
  CHECK(shapes.first.get<FclCheck>().settings.scene == FclCheck::Settings::Scene::estimated_shapes);
  CHECK(make_checker("heightmap").first.holds<HeightMapClearance>());
  CHECK(make_checker("fcl").keep_out.settings.radius == 0.0f);  // no keep-out by default
  CHECK(make_fusion("max").holds<MaxFusion>());
  CHECK(make_fusion("either").holds<EitherFusion>());
  for (const std::string& f : strategy_flags()) CHECK_NOTHROW(make_strategy(f));
  for (const std::string& f : checker_flags()) CHECK_NOTHROW(make_checker(f));
  for (const std::string& f : fusion_flags()) CHECK_NOTHROW(make_fusion(f));
  CHECK_THROWS_WITH(make_fusion("radial"),
                    Catch::Contains("expected radial-exp, radial-exp-0.6, radial-exp-0.4, linear, max or either"));

  Strategy s = make_strategy("random");
  set_push_geometry(s, 0.1f, 0.03f);
  CHECK(s.get<RandomPush>().settings.distance == 0.1f);
  CHECK(s.get<RandomPush>().settings.push_height == 0.03f);
  Strategy none = make_strategy("none");
  CHECK_NOTHROW(set_push_geometry(none, 0.1f, 0.03f));  // nothing to set
}

TEST_CASE("policies: a noisy sensor's table noise and lost pixels are not obstacles", "[app][policies]") {
  Checker exact = make_checker("fcl");
  const FclCheck::Settings before = exact.first.get<FclCheck>().settings;
  adapt_to_sensor(exact, SensorModel::exact(), 1.0f);
  CHECK(exact.first.get<FclCheck>().settings.min_height == before.min_height);
  CHECK(exact.first.get<FclCheck>().settings.unknown_is_obstacle == before.unknown_is_obstacle);

  const SensorModel d435 = SensorModel::realsense_d435();
  Checker fcl = make_checker("fcl");
  adapt_to_sensor(fcl, d435, 1.0f);
  CHECK(fcl.first.get<FclCheck>().settings.min_height == Approx(3.0 * d435.depth_sigma(1.0)));
  CHECK_FALSE(fcl.first.get<FclCheck>().settings.unknown_is_obstacle);
  Checker hm = make_checker("heightmap");
  adapt_to_sensor(hm, d435, 1.0f);
  CHECK_FALSE(hm.first.get<HeightMapClearance>().settings.unknown_is_obstacle);
}

TEST_CASE("policies: the compiled FCL check answers as PushFeasibility with the same settings", "[app][policies]") {
  // Two 5 cm blocks, pixels u 250-259 and 280-289, rows 250-259 (tests/fcl's scene).
  test_scene::Scene scene;
  for (int u : {250, 280})
    scene.estimates.push_back(test_scene::square(
        u, 250, 10, [](int, int) { return 0.5f; }, 0.05f));
  scene.build();
  int shifted = 0, refused = 0, n = 0;
  for (const char* flag : {"fcl", "fcl-shapes"})
    for (bool box_tip : {false, true}) {
      Checker c = make_checker(flag);
      if (box_tip) {  // a box tip that may not move back: a descent onto a block is refused
        c.first.get<FclCheck>().settings.tip = FclCheck::Settings::Tip::box;
        c.first.get<FclCheck>().settings.max_shift = 0.0f;
      }
      PushFeasibility reference;
      reference.settings = c.first.get<FclCheck>().settings;
      for (float x = -0.05f; x <= 0.12f; x += 0.013f)
        for (const Vec2& d : {Vec2(1.0f, 0.0f), Vec2(0.0f, 1.0f), Vec2(-0.6f, 0.8f)}) {
          Push p;
          p.start = Vec3(x, -0.011f, 0.02f);
          p.direction = Vec3(d.x(), d.y(), 0.0f).normalized();
          p.distance = 0.12f;
          const FeasibilityResult got = c.first.check(p, scene.context());
          const FeasibilityResult want = reference.check(p, scene.context());
          CHECK(got.feasible == want.feasible);
          CHECK(got.reason == want.reason);
          CHECK(got.shifted == want.shifted);
          CHECK(got.push.start == want.push.start);
          CHECK(got.push.distance == want.push.distance);
          shifted += want.feasible && want.shifted > 0.0f;
          refused += !want.feasible;
          ++n;
        }
    }
  CHECK(shifted > 0);  // the comparison covers moved and refused pushes, not only clear ones
  CHECK(refused > 0);
  CHECK(refused < n);
}

namespace {
struct RefuseFar {  // refuses starts right of x = 0.25
  FeasibilityResult check(const Push& p, const PushContext&) const {
    FeasibilityResult r;
    r.push = p;
    r.feasible = p.start.x() <= 0.25f;
    if (!r.feasible) r.reason = "far";
    return r;
  }
};
// A box top seen from above: 12 x 8 points at 6 cm.
Cloud box_top() {
  Cloud partial(3, 96);
  for (int i = 0; i < 96; ++i) partial.col(i) = Vec3(0.005f * (i % 12), 0.005f * (i / 12), 0.06f);
  return partial;
}
}  // namespace

TEST_CASE("policies: the arm's reach is the last check, empty by default", "[app][policies]") {
  const std::vector<ObjectEstimate> estimates;
  const HeightMap heights;
  const UncertaintyMap uncertainty;
  const std::vector<int> counts;
  const PushContext ctx{estimates, heights, uncertainty, counts, 0, PushBudget{}, 0};
  Push p;
  p.start = Vec3(0.3f, 0.3f, 0.02f);
  p.direction = Vec3::UnitX();
  p.distance = 0.3f;  // the workspace clip shortens it to 0.2 m
  Checker c = make_checker("workspace");
  CHECK_FALSE(c.reach.reach);
  const FeasibilityResult open = c.check(p, ctx);
  CHECK(open.feasible);
  CHECK(open.clipped);
  c.reach.set(RefuseFar{});
  const FeasibilityResult left = c.check(p, ctx);
  CHECK_FALSE(left.feasible);
  CHECK(left.clipped);  // the earlier checks' changes are kept
  CHECK_THAT(left.reason, Catch::EndsWith("; far"));
  p.start.x() = 0.1f;
  CHECK(c.check(p, ctx).feasible);
  // The keep-out disk comes before the reach: its refusal is the one reported.
  c.keep_out.settings.centre = Vec2(0.25f, 0.3f);
  c.keep_out.settings.radius = 0.05f;
  const FeasibilityResult kept_out = c.check(p, ctx);
  CHECK_FALSE(kept_out.feasible);
  CHECK_THAT(kept_out.reason, Catch::Contains("keep-out"));
}

TEST_CASE("estimators: a policy holds its estimators by value, so nothing dangles", "[app][policies]") {
  Cloud partial(3, 40);
  for (int i = 0; i < 40; ++i) partial.col(i) = Vec3(0.01f * (i % 8), 0.01f * (i / 8), 0.03f);
  const ObjectFrame frame = object_frame(partial);
  AnyScale scale;
  AnyShape shape;
  CHECK_THROWS_WITH(scale.estimate(partial, frame, 1), Catch::Contains("no estimators set"));
  {
    const Estimators prism = Estimators::make("prism", "");
    scale.est = prism;
    shape.est = prism;
  }  // the handle it was set from is gone
  const ScaleEstimate s = scale.estimate(partial, frame, 1);
  const ShapeEstimate e = shape.estimate(partial, frame, s, 2);
  CHECK(e.points.cols() > partial.cols());  // the prism completes the cloud
  // The same as from a live handle.
  const Estimators again = Estimators::make("prism", "");
  const ShapeEstimate f =
      AnyShape{again, nullptr}.estimate(partial, frame, AnyScale{again, nullptr}.estimate(partial, frame, 1), 2);
  CHECK(f.points == e.points);
}

TEST_CASE("estimators: union returns learned's completion, then the paper's accepted points on the same scale",
          "[app][policies]") {
  const Cloud partial = box_top();
  const ObjectFrame frame = object_frame(partial);
  const Estimators learned = Estimators::make("learned", CLUTTEREST_DEFAULT_MODEL);
  const Estimators paper_seen = Estimators::make("paper-seen", CLUTTEREST_DEFAULT_MODEL);
  const Estimators both = Estimators::make("union", CLUTTEREST_DEFAULT_MODEL);
  const ScaleEstimate s = AnyScale{both, nullptr}.estimate(partial, frame, 1);
  // The scale is learned's (prism-guided), as paper-seen's is.
  CHECK(s.factors == AnyScale{learned, nullptr}.estimate(partial, frame, 1).factors);
  CHECK(s.factors == AnyScale{paper_seen, nullptr}.estimate(partial, frame, 1).factors);
  const ShapeEstimate u = AnyShape{both, nullptr}.estimate(partial, frame, s, 2);
  const ShapeEstimate a = AnyShape{learned, nullptr}.estimate(partial, frame, s, derive_seed(2, 1));
  // paper-seen's points are the paper's accepted ones followed by the observed ones.
  const ShapeEstimate b = AnyShape{paper_seen, nullptr}.estimate(partial, frame, s, derive_seed(2, 2));
  REQUIRE(!b.fallback);
  const Eigen::Index nb = b.points.cols() - partial.cols();
  // The paper's part is capped at learned's proposal count (4096): a subsample of what it accepted.
  const Eigen::Index nu = u.points.cols() - a.points.cols();
  CHECK(nu == std::min<Eigen::Index>(nb, 4096));
  CHECK(u.points.leftCols(a.points.cols()) == a.points);
  int found = 0;
  for (Eigen::Index i = a.points.cols(); i < u.points.cols(); ++i)
    for (Eigen::Index j = 0; j < nb; ++j)
      if (u.points.col(i) == b.points.col(j) && u.uncertainty[i] == std::max(b.uncertainty[j], 0.5f)) {
        ++found;
        break;
      }
  CHECK(found == nu);
  CHECK(u.accepted == a.accepted + b.accepted);
}

TEST_CASE("estimators: the realistic sensor's table changes U_shape only - the observed points get its measured rate",
          "[app][policies]") {
  // Every program's default names a real estimator, and the realistic sensor has its own.
  const std::vector<std::string> names = estimator_names();
  for (const char* s : {"exact", "realistic"})
    CHECK(std::find(names.begin(), names.end(), default_estimator_for(s)) != names.end());
  CHECK(std::string(default_estimator_for("exact")) == default_estimator);
  CHECK(std::string(default_estimator_for("realistic")) == "union-calibrated-realistic");
  const Cloud partial = box_top();
  const ObjectFrame frame = object_frame(partial);
  const Estimators raw = Estimators::make("union-raw", CLUTTEREST_DEFAULT_MODEL);
  const Estimators exact = Estimators::make("union-calibrated", CLUTTEREST_DEFAULT_MODEL);
  const Estimators real = Estimators::make("union-calibrated-realistic", CLUTTEREST_DEFAULT_MODEL);
  const ScaleEstimate s = AnyScale{exact, nullptr}.estimate(partial, frame, 1);
  const ShapeEstimate r = AnyShape{raw, nullptr}.estimate(partial, frame, s, 2);
  const ShapeEstimate a = AnyShape{exact, nullptr}.estimate(partial, frame, s, 2);
  const ShapeEstimate b = AnyShape{real, nullptr}.estimate(partial, frame, s, 2);
  REQUIRE(a.points == r.points);
  REQUIRE(b.points == r.points);
  // Points within 0.5 mm of an observed one with a raw U_shape under 0.02: the exact table's rate
  // there is 0, the realistic one's 0.021 (estimators.cpp, both fitted tables' first bin).
  int near = 0;
  bool other = false;
  for (Eigen::Index i = 0; i < r.points.cols(); ++i) {
    other = other || a.uncertainty[i] != b.uncertainty[i];
    const float d = (partial.colwise() - r.points.col(i)).colwise().norm().minCoeff();
    if (d >= 0.0005f || r.uncertainty[i] >= 0.02f) continue;
    ++near;
    CHECK(a.uncertainty[i] == 0.0f);
    CHECK(b.uncertainty[i] == Approx(0.021f));
  }
  CHECK(near >= partial.cols());  // the observed points themselves at least
  CHECK(other);
}

TEST_CASE("estimators: union-calibrated-scale keeps the points and U_shape - U_scale from the measured table",
          "[app][policies]") {
  const Cloud partial = box_top();
  const ObjectFrame frame = object_frame(partial);
  const Estimators plain = Estimators::make("union-calibrated", CLUTTEREST_DEFAULT_MODEL);
  const Estimators both = Estimators::make("union-calibrated-scale", CLUTTEREST_DEFAULT_MODEL);
  const ScaleEstimate a = AnyScale{plain, nullptr}.estimate(partial, frame, 1);
  const ScaleEstimate b = AnyScale{both, nullptr}.estimate(partial, frame, 1);
  CHECK(b.factors == a.factors);
  // scale_calibration_2mm() in estimators.cpp: the bin of the raw U_scale gives the value.
  const std::vector<float> edges = {0.0f, 0.0001f, 0.001f, 0.003f, 0.01f, 0.03f, 0.1f, 0.3f};
  const std::vector<float> values = {0.051f, 0.111f, 0.227f, 0.255f, 0.405f, 0.581f, 0.714f, 0.714f};
  std::size_t bin = 0;
  for (std::size_t k = 0; k < edges.size(); ++k)
    if (a.uncertainty >= edges[k]) bin = k;
  CHECK(b.uncertainty == values[bin]);
  // The shape does not read U_scale: the same points and U_shape from either scale estimate.
  const ShapeEstimate sa = AnyShape{plain, nullptr}.estimate(partial, frame, a, 2);
  const ShapeEstimate sb = AnyShape{both, nullptr}.estimate(partial, frame, b, 2);
  CHECK(sb.points == sa.points);
  CHECK(sb.uncertainty == sa.uncertainty);
}
