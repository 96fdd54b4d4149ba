#include "clutterest_app/draw.hpp"

#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <filesystem>

#include "clutterest/estimate/passthrough.hpp"
#include "clutterest/explore/explorer.hpp"
#include "clutterest/explore/scripted_world.hpp"
#include "clutterest/interaction/feasibility.hpp"
#include "clutterest/interaction/uncertainty_guided.hpp"
#include "clutterest_app/png.hpp"

using namespace clutterest;
using namespace clutterest_app;

TEST_CASE("colormap ends and arrows land on the right pixels", "[map]") {
  const Rgb lo = colormap(0.0f), hi = colormap(1.0f);
  CHECK((lo.r == 68 && lo.g == 1 && lo.b == 84));
  CHECK((hi.r == 253 && hi.g == 231 && hi.b == 37));
  CHECK(colormap(2.0f).r == hi.r);
  CHECK(colormap(std::nanf("")).r == lo.r);
  ColorImage img(50, 50, Rgb{0, 0, 0});
  draw_arrow(img, 5, 25, 40, 25, {255, 0, 0}, 1.0f, 8.0f);
  CHECK(img(5, 25).r == 255);
  CHECK(img(20, 25).r == 255);
  CHECK(img(40, 25).r == 255);
  CHECK(img(20, 20).r == 0);
  CHECK(img(34, 22).r == 255);  // head, upper barb
  CHECK(img(34, 28).r == 255);  // head, lower barb
  CHECK(clutterest_app::instance_color(0).r == 40);
  CHECK(!(clutterest_app::instance_color(1).r == clutterest_app::instance_color(2).r &&
          clutterest_app::instance_color(1).g == clutterest_app::instance_color(2).g));
  // map_pixel is the continuous form of MapGrid::pixel.
  const MapGrid g;
  const auto p = map_pixel(g, g.centre(123, 45).x(), g.centre(123, 45).y());
  CHECK(p[0] == Approx(123.0f).margin(1e-3));
  CHECK(p[1] == Approx(45.0f).margin(1e-3));
}

TEST_CASE("map figures of a scripted scene", "[map]") {
  // A small cluster; the figures go to the build tree for a look (Fig. 4 / Fig. 10 style).
  ScriptedWorld world({ScriptedObject::box({-0.06f, 0.02f}, {0.05f, 0.08f, 0.12f}, 0.4f),
                       ScriptedObject::box({0.03f, 0.0f}, {0.06f, 0.06f, 0.05f}),
                       ScriptedObject::cylinder({0.0f, 0.09f}, 0.07f, 0.1f),
                       ScriptedObject::cylinder({0.1f, -0.08f}, 0.06f, 0.15f)});
  InteractiveExplorer<PassthroughShape, PassthroughScale, RadialExpFusion, UncertaintyGuidedPush, HeightMapClearance>
      ex;
  const Observation obs = world.observe();
  const auto est = ex.estimate(obs, 0);
  MapBuilder b;
  const HeightMap hm = b.heights(obs, est);
  const UncertaintyMap um = b.uncertainty(est, hm);
  const std::vector<int> counts(est.size(), 0);
  const PushContext ctx{est, hm, um, counts, 0, PushBudget{}, 0};
  const auto cand = ex.strategy.candidates(ctx);
  REQUIRE(!cand.empty());
  // The first candidate the checker accepts (as the explorer does).
  FeasibilityResult r;
  std::size_t chosen = 0;
  for (; chosen < cand.size() && !r.feasible; ++chosen) r = ex.checker.check(cand[chosen], ctx);
  REQUIRE(r.feasible);
  --chosen;
  const std::string dir = std::string(CLUTTEREST_BINARY_DIR) + "/test_out/figures";
  std::filesystem::create_directories(dir);
  write_png_rgb(dir + "/height.png", render_height_map(hm));
  write_png_rgb(dir + "/instance.png", render_instance_map(hm.instance));
  ColorImage u = render_uncertainty_map(um, &r.push);
  draw_push(u, um.grid, cand[chosen], {120, 120, 255});  // the unshifted candidate, blue
  draw_push(u, um.grid, r.push);
  write_png_rgb(dir + "/uncertainty.png", u);
  // The arrow starts at the push start pixel.
  const auto s = map_pixel(um.grid, r.push.start.x(), r.push.start.y());
  const Rgb at = u(static_cast<int>(std::lround(s[0])), static_cast<int>(std::lround(s[1])));
  CHECK((at.r == 255 && at.g == 255 && at.b == 255));
}
