#include "clutterest_app/policies.hpp"

#include "clutterest_app/estimators.hpp"

#include <catch2/catch.hpp>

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
  REQUIRE(shapes.first.holds<PushFeasibility>());
  CHECK(shapes.first.get<PushFeasibility>().settings.scene == PushFeasibility::Scene::estimated_shapes);
  CHECK(make_checker("heightmap").first.holds<HeightMapClearance>());
  CHECK(make_checker("fcl").keep_out.settings.radius == 0.0f);  // no keep-out by default
  CHECK(make_fusion("max").holds<MaxFusion>());
  for (const std::string& f : strategy_flags()) CHECK_NOTHROW(make_strategy(f));
  for (const std::string& f : checker_flags()) CHECK_NOTHROW(make_checker(f));
  for (const std::string& f : fusion_flags()) CHECK_NOTHROW(make_fusion(f));
  CHECK_THROWS_WITH(make_fusion("radial"), Catch::Contains("expected radial-exp, linear or max"));

  Strategy s = make_strategy("random");
  set_push_geometry(s, 0.1f, 0.03f);
  CHECK(s.get<RandomPush>().settings.distance == 0.1f);
  CHECK(s.get<RandomPush>().settings.push_height == 0.03f);
  Strategy none = make_strategy("none");
  CHECK_NOTHROW(set_push_geometry(none, 0.1f, 0.03f));  // nothing to set
}

TEST_CASE("policies: a noisy sensor's table noise and lost pixels are not obstacles", "[app][policies]") {
  Checker exact = make_checker("fcl");
  const PushFeasibility::Settings before = exact.first.get<PushFeasibility>().settings;
  adapt_to_sensor(exact, SensorModel::exact(), 1.0f);
  CHECK(exact.first.get<PushFeasibility>().settings.min_height == before.min_height);
  CHECK(exact.first.get<PushFeasibility>().settings.unknown_is_obstacle == before.unknown_is_obstacle);

  const SensorModel d435 = SensorModel::realsense_d435();
  Checker fcl = make_checker("fcl");
  adapt_to_sensor(fcl, d435, 1.0f);
  CHECK(fcl.first.get<PushFeasibility>().settings.min_height == Approx(3.0 * d435.depth_sigma(1.0)));
  CHECK_FALSE(fcl.first.get<PushFeasibility>().settings.unknown_is_obstacle);
  Checker hm = make_checker("heightmap");
  adapt_to_sensor(hm, d435, 1.0f);
  CHECK_FALSE(hm.first.get<HeightMapClearance>().settings.unknown_is_obstacle);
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
