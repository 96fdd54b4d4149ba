#include "clutterest/fcl/push_feasibility.hpp"

#include <catch2/catch.hpp>

#include "../interaction/test_scene.hpp"
#include "clutterest/estimate/passthrough.hpp"
#include "clutterest/explore/explorer.hpp"
#include "clutterest/explore/scripted_world.hpp"
#include "clutterest/interaction/uncertainty_guided.hpp"

using namespace clutterest;
using test_scene::Scene;
using test_scene::square;

namespace {
Push push_at(Vec2 s, Vec2 d, int object = -1, float dist = 0.15f, float z = 0.02f) {
  Push p;
  p.start = Vec3(s.x(), s.y(), z);
  p.direction = Vec3(d.x(), d.y(), 0.0f).normalized();
  p.distance = dist;
  p.object = object;
  return p;
}
// Object 0: 5 cm tall, pixels u 250-259, v 250-259 (x in [0, 0.02), y in (-0.02, 0]).
// Object 1: 5 cm tall, pixels u 280-289, same rows (x in [0.06, 0.08)).
Scene two_in_a_row() {
  Scene s;
  s.estimates.push_back(square(
      250, 250, 10, [](int, int) { return 0.5f; }, 0.05f));
  s.estimates.push_back(square(
      280, 250, 10, [](int, int) { return 0.5f; }, 0.05f));
  s.build();
  return s;
}
}  // namespace

TEST_CASE("FCL feasibility: a clear descent passes unchanged", "[feasibility]") {
  Scene s = two_in_a_row();
  PushFeasibility f;
  const Push p = push_at({-0.1f, -0.01f}, {0.0f, 1.0f});
  const auto rep = f.analyse(p, s.context());
  REQUIRE(rep.result.feasible);
  CHECK(rep.result.shifted == 0.0f);
  CHECK(rep.result.push.start == p.start);
  CHECK(rep.result.push.direction == p.direction);
  CHECK(rep.result.push.distance == p.distance);
  CHECK(rep.result.reason.empty());
  CHECK(rep.sweep_objects.empty());
}

TEST_CASE("FCL feasibility: a descent onto an object is detected and shifted back", "[feasibility]") {
  Scene s = two_in_a_row();
  for (auto tip : {PushFeasibility::Tip::capsule, PushFeasibility::Tip::box}) {
    PushFeasibility f;
    f.settings.tip = tip;
    const Push p = push_at({0.011f, -0.011f}, {1.0f, 0.0f}, 0);
    const auto rep = f.analyse(p, s.context());
    REQUIRE(rep.result.feasible);
    CHECK(rep.columns > 0);
    // Clear once the 1 cm tip is left of x = 0: shift > 2.1 cm, in 4 mm steps.
    CHECK(rep.result.shifted > 0.021f);
    CHECK(rep.result.shifted <= 0.0241f);
    CHECK(rep.result.push.start.x() <= -0.01f + 1e-5f);
    CHECK(rep.result.push.start.y() == Approx(p.start.y()));
    CHECK_THAT(rep.result.reason, Catch::Contains("moved back"));
    // The sweep then meets object 0 first, then object 1.
    REQUIRE(rep.sweep_objects.size() == 2);
    CHECK(rep.sweep_objects[0] == 0);
    CHECK(rep.sweep_objects[1] == 1);
  }
  // A low object does not block the descent (tip bottom 1 cm above the table).
  Scene low;
  low.estimates.push_back(square(
      250, 250, 10, [](int, int) { return 0.5f; }, 0.008f));
  low.build();
  PushFeasibility f;
  CHECK(f.check(push_at({0.011f, -0.011f}, {1.0f, 0.0f}), low.context()).shifted == 0.0f);
  // No room: rejected.
  f.settings.max_shift = 0.01f;
  const auto r = f.check(push_at({0.011f, -0.011f}, {1.0f, 0.0f}), s.context());
  CHECK_FALSE(r.feasible);
  CHECK_THAT(r.reason, Catch::Contains("descent blocked"));
}

TEST_CASE("FCL feasibility: sweep order, table, workspace, estimated shapes", "[feasibility]") {
  Scene s = two_in_a_row();
  PushFeasibility f;
  f.settings.reject_other_first = true;
  // Aimed at object 1 but passing through object 0 first: rejected.
  auto r = f.analyse(push_at({-0.03f, -0.01f}, {1.0f, 0.0f}, 1), s.context());
  CHECK_FALSE(r.result.feasible);
  CHECK_THAT(r.result.reason, Catch::Contains("before the target"));
  // Aimed at object 0: fine.
  CHECK(f.check(push_at({-0.03f, -0.01f}, {1.0f, 0.0f}, 0), s.context()).feasible);
  // Into the table.
  CHECK_FALSE(f.check(push_at({-0.1f, 0.1f}, {1.0f, 0.0f}, -1, 0.15f, 0.008f), s.context()).feasible);
  // Leaving the workspace: clipped.
  const auto c = f.check(push_at({0.4f, 0.3f}, {1.0f, 0.0f}), s.context());
  CHECK(c.feasible);
  CHECK(c.clipped);
  CHECK(c.push.distance == Approx(0.1f).margin(1e-4));
  // Hidden part: the completion reaches where the camera saw only the table. The height-map
  // scene lets the descent through, the estimated-shapes scene does not.
  Scene h;
  h.estimates.push_back(square(
      250, 250, 10, [](int, int) { return 0.5f; }, 0.05f));
  h.build({1});                                    // object 1 not seen: the height map has its heights but label 0
  for (auto& x : h.heights.height.data) x = 0.0f;  // and the camera saw the table there
  const Push onto = push_at({0.011f, -0.011f}, {1.0f, 0.0f});
  PushFeasibility hm;
  CHECK(hm.check(onto, h.context()).shifted == 0.0f);
  PushFeasibility sh;
  sh.settings.scene = PushFeasibility::Scene::estimated_shapes;
  CHECK(sh.check(onto, h.context()).shifted > 0.02f);
  // Unobserved cells are obstacles by default.
  Scene u = two_in_a_row();
  int pu = 0, pv = 0;
  REQUIRE(u.heights.grid.pixel(-0.1f, -0.01f, pu, pv));
  u.heights.height(pu, pv) = std::nanf("");
  CHECK(PushFeasibility{}.check(push_at({-0.1f, -0.01f}, {0.0f, 1.0f}), u.context()).shifted > 0.0f);
}

TEST_CASE("the explorer runs with the FCL checker", "[feasibility]") {
  struct CentreField {
    ShapeEstimate estimate(const Cloud& partial, const ObjectFrame&, const ScaleEstimate&, std::uint64_t) const {
      ShapeEstimate s;
      s.points = partial;
      s.uncertainty.resize(partial.cols());
      for (Eigen::Index i = 0; i < partial.cols(); ++i) {
        s.uncertainty[i] = 0.6f * std::exp(-partial.col(i).head<2>().norm() / 0.05f);
      }
      return s;
    }
  };
  ScriptedWorld world({ScriptedObject::box({-0.05f, 0.0f}, {0.04f, 0.04f, 0.05f}),
                       ScriptedObject::box({0.05f, 0.0f}, {0.04f, 0.04f, 0.05f}, 0.3f),
                       ScriptedObject::cylinder({0.0f, 0.08f}, 0.05f, 0.06f)});
  InteractiveExplorer<CentreField, PassthroughScale, RadialExpFusion, UncertaintyGuidedPush, PushFeasibility> ex;
  ex.fusion.settings.lambda = 1.0f;
  ex.settings.keep_maps = false;
  const auto r = ex.run(world);
  CHECK(r.stop == StopReason::all_certain);
  CHECK(r.pushes >= 1);
  CHECK(r.executed == r.pushes);  // no descent collisions in the world
}
