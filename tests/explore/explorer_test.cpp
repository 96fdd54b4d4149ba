#include "clutterest/explore/explorer.hpp"

#include <catch2/catch.hpp>

#include <set>

#include "clutterest/estimate/passthrough.hpp"
#include "clutterest/explore/scripted_world.hpp"
#include "clutterest/interaction/exposure_push.hpp"
#include "clutterest/interaction/random_push.hpp"
#include "clutterest/interaction/uncertainty_guided.hpp"

namespace explorer_test {  // its own: a unity batch holds other files with helpers of the same names
using namespace clutterest;

namespace {
// Clutter in a scripted form: the shape uncertainty of a point falls with its distance from the
// workspace centre, where the objects start. Pushing an object outwards makes it certain.
struct CentreFieldShape {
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
static_assert(ShapeEstimatorLike<CentreFieldShape>);

// A coarser camera and map than the defaults keep the test fast under the sanitizers:
// 320 x 320 pixels (3.3 mm at the table) onto a 250 x 250 map of 4 mm.
ScriptedWorld cluster() {
  ScriptedWorld w({ScriptedObject::box({-0.05f, 0.0f}, {0.04f, 0.04f, 0.05f}),
                   ScriptedObject::box({0.05f, 0.0f}, {0.04f, 0.04f, 0.05f}, 0.3f),
                   ScriptedObject::cylinder({0.0f, 0.08f}, 0.05f, 0.06f)});
  w.settings.camera.intrinsics = {320, 320, 300.0f, 300.0f, 159.5f, 159.5f};
  return w;
}
constexpr int kMapPixels = 250;

template <class Strategy>
using Explorer = InteractiveExplorer<CentreFieldShape, PassthroughScale, RadialExpFusion, Strategy, HeightMapClearance>;

template <class Strategy>
Explorer<Strategy> make_explorer() {
  Explorer<Strategy> e;
  e.fusion.settings.lambda = 1.0f;  // fused = the field
  e.scale.settings.uncertainty = 0.0f;
  e.settings.map.grid.width = e.settings.map.grid.height = kMapPixels;
  e.settings.map.grid.resolution = 0.004f;
  return e;
}

void check_budgets(const ExplorationResult& r, const PushBudget& b) {
  CHECK(r.pushes <= b.total);
  std::map<int, int> per_track;
  for (const auto& s : r.steps) {
    if (!s.push) continue;
    REQUIRE(s.push->object >= 0);
    ++per_track[s.tracks[static_cast<std::size_t>(s.push->object)]];
  }
  for (const auto& [t, n] : per_track) CHECK(n <= b.per_object);
}
}  // namespace

TEST_CASE("explorer on the scripted world stops by the rule and records every step", "[explorer]") {
  ScriptedWorld world = cluster();
  auto ex = make_explorer<UncertaintyGuidedPush>();
  std::vector<int> seen_steps;
  const ExplorationResult r = ex.run(world, [&](const ExplorationStep& s) { seen_steps.push_back(s.index); });
  CHECK(r.stop == StopReason::all_certain);
  CHECK(seen_steps.size() == r.steps.size());
  CHECK(seen_steps.back() == static_cast<int>(r.steps.size()) - 1);
  REQUIRE(r.pushes >= 1);
  CHECK(r.executed == r.pushes);
  REQUIRE(r.steps.size() == static_cast<std::size_t>(r.pushes) + 1);
  CHECK(world.pushes.size() == static_cast<std::size_t>(r.pushes));
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    const ExplorationStep& s = r.steps[k];
    CHECK(s.index == static_cast<int>(k));
    REQUIRE(s.estimates.size() == 3);
    CHECK(s.object_uncertainty.size() == 3);
    CHECK(s.tracks.size() == 3);
    CHECK(s.heights.height.width == kMapPixels);
    CHECK(s.uncertainty.uncertainty.width == kMapPixels);
    for (const auto& e : s.estimates) CHECK(e.fused.size() == e.shape.points.cols());
    const bool last = k + 1 == r.steps.size();
    CHECK(s.push.has_value() == !last);
    CHECK(s.outcome.has_value() == !last);
    CHECK((s.stop == StopReason::none) == !last);
    if (!last) {
      CHECK(!s.candidates.empty());
      CHECK(!s.checks.empty());
      CHECK(s.checks.back().feasible);
      CHECK(s.outcome->status == PushStatus::executed);
      // The push went to the most uncertain object (Eq. (8)).
      const auto& u = s.object_uncertainty;
      CHECK(u[static_cast<std::size_t>(s.push->object)] == *std::max_element(u.begin(), u.end()));
    }
  }
  for (float u : r.last().object_uncertainty) CHECK(u < 0.15f);
  CHECK(*std::max_element(r.steps[0].object_uncertainty.begin(), r.steps[0].object_uncertainty.end()) > 0.15f);
  check_budgets(r, ex.settings.budget);
  // The three objects keep their tracks.
  for (const auto& s : r.steps) CHECK(std::set<int>(s.tracks.begin(), s.tracks.end()) == std::set<int>{0, 1, 2});
}

TEST_CASE("explorer: budgets hold, unstable ids are tracked, threads do not change results", "[explorer]") {
  auto ex = make_explorer<UncertaintyGuidedPush>();
  ex.settings.budget.threshold = 0.0f;  // never certain: only budgets end the run
  ex.settings.keep_maps = false;
  ScriptedWorld world = cluster();
  world.settings.shuffle_ids = true;
  world.settings.seed = 5;
  const ExplorationResult r = ex.run(world);
  CHECK((r.stop == StopReason::no_candidates || r.stop == StopReason::no_feasible_push));
  CHECK(r.pushes <= 6);
  check_budgets(r, ex.settings.budget);
  for (const auto& s : r.steps) CHECK(std::set<int>(s.tracks.begin(), s.tracks.end()) == std::set<int>{0, 1, 2});
  CHECK(r.steps[0].heights.height.empty());  // keep_maps = false
  CHECK(r.steps[0].uncertainty.objects.size() == 3);

  ex.settings.budget.total = 2;
  ScriptedWorld w2 = cluster();
  const ExplorationResult t = ex.run(w2);
  CHECK(t.stop == StopReason::total_budget);
  CHECK(t.pushes == 2);

  // Thread count: identical estimates.
  ScriptedWorld w3 = cluster();
  const Observation obs = w3.observe();
  ex.settings.threads = 1;
  const auto one = ex.estimate(obs, 3);
  ex.settings.threads = 2;
  const auto two = ex.estimate(obs, 3);
  REQUIRE(one.size() == two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    CHECK(one[i].instance == two[i].instance);
    CHECK(one[i].fused == two[i].fused);
    CHECK(one[i].shape.points == two[i].shape.points);
  }
}

TEST_CASE("explorer runs the random and exposure strategies within budgets", "[explorer]") {
  {
    auto ex = make_explorer<RandomPush>();
    ex.settings.seed = 11;
    ex.settings.keep_maps = false;
    ScriptedWorld w = cluster();
    const auto r = ex.run(w);
    CHECK(r.stop != StopReason::none);
    check_budgets(r, ex.settings.budget);
    ScriptedWorld w2 = cluster();
    const auto again = ex.run(w2);  // same seed, same pushes
    REQUIRE(again.pushes == r.pushes);
    for (std::size_t k = 0; k < w.pushes.size(); ++k) CHECK(w.pushes[k].start == w2.pushes[k].start);
  }
  {
    auto ex = make_explorer<ExposurePush>();
    ex.settings.keep_maps = false;
    ScriptedWorld w = cluster();
    const auto r = ex.run(w);
    CHECK(r.stop != StopReason::none);
    CHECK(r.pushes >= 1);
    check_budgets(r, ex.settings.budget);
  }
}

TEST_CASE("explorer: an empty scene stops at once", "[explorer]") {
  ScriptedWorld w;
  auto ex = make_explorer<UncertaintyGuidedPush>();
  const auto r = ex.run(w);
  CHECK(r.stop == StopReason::no_objects);
  CHECK(r.steps.size() == 1);
  CHECK(r.pushes == 0);
}

namespace {
// The observed points plus two guesses per object: one 5 cm above its centroid (the camera saw
// the table or the object's top there, farther away: free space) and one 1 cm under the table
// (hidden behind what the camera saw).
struct GuessingShape {
  ShapeEstimate estimate(const Cloud& partial, const ObjectFrame&, const ScaleEstimate&, std::uint64_t) const {
    const Vec3 c = partial.rowwise().mean();
    ShapeEstimate s;
    s.points.resize(3, partial.cols() + 2);
    s.points.leftCols(partial.cols()) = partial;
    s.points.col(partial.cols()) = Vec3(c.x(), c.y(), partial.row(2).maxCoeff() + 0.05f);
    s.points.col(partial.cols() + 1) = Vec3(c.x(), c.y(), -0.01f);
    s.uncertainty = Scalars::Constant(partial.cols() + 2, 0.3f);
    s.uncertainty[partial.cols()] = 0.9f;  // follows its point when carved
    return s;
  }
};
}  // namespace

TEST_CASE("explorer: completed points in observed free space are carved away before fusion", "[explorer]") {
  ScriptedWorld w = cluster();
  const Observation obs = w.observe();
  InteractiveExplorer<GuessingShape, PassthroughScale, RadialExpFusion, UncertaintyGuidedPush, HeightMapClearance> ex;
  const std::vector<ObjectEstimate> carved = ex.estimate(obs, 0);
  ex.settings.carve_free_space = false;
  const std::vector<ObjectEstimate> kept = ex.estimate(obs, 0);
  REQUIRE(carved.size() == 3);
  REQUIRE(kept.size() == 3);
  for (std::size_t k = 0; k < carved.size(); ++k) {
    const Eigen::Index n = carved[k].partial.cols();
    REQUIRE(kept[k].shape.points.cols() == n + 2);
    // The point above the object is gone with its uncertainty; the observed points and the hidden one stay.
    REQUIRE(carved[k].shape.points.cols() == n + 1);
    CHECK(carved[k].shape.points.leftCols(n) == carved[k].partial);
    CHECK(carved[k].shape.points(2, n) == Approx(-0.01f));
    CHECK(carved[k].shape.uncertainty.maxCoeff() == Approx(0.3f));
    CHECK(carved[k].fused.size() == n + 1);
  }
}

namespace {
// Two fixed candidates, best first: A starts left of the cluster, B right of it.
struct TwoPushes {
  std::vector<Push> candidates(const PushContext& ctx) const {
    Push a, b;
    a.start = Vec3(-0.12f, 0.0f, 0.02f);
    a.direction = Vec3(1.0f, 0.0f, 0.0f);
    b.start = Vec3(0.12f, 0.0f, 0.02f);
    b.direction = Vec3(-1.0f, 0.0f, 0.0f);
    a.distance = b.distance = 0.02f;
    a.object = b.object = -1;
    std::vector<Push> out;
    for (const Push& p : {a, b})
      if (ctx.pushes_done < ctx.budget.total) out.push_back(p);
    return out;
  }
};
static_assert(InteractionStrategy<TwoPushes>);
// The arm cannot reach anything left of x = 0.
struct HalfReachable {
  ScriptedWorld world = cluster();
  int refused = 0;
  Observation observe() { return world.observe(); }
  PushOutcome execute(const Push& p) {
    if (p.start.x() < 0.0f) {
      ++refused;
      return {PushStatus::unreachable, "out of reach", 0};
    }
    return world.execute(p);
  }
};
static_assert(World<HalfReachable>);
}  // namespace

TEST_CASE("explorer: a push the world did not execute is never chosen again", "[explorer]") {
  HalfReachable world;
  auto ex = make_explorer<TwoPushes>();
  ex.settings.budget.threshold = 0.0f;  // never certain: the budget ends the run
  ex.settings.budget.total = 3;
  const ExplorationResult r = ex.run(world);
  REQUIRE(r.steps.size() == 4);
  CHECK(world.refused == 1);
  REQUIRE(r.steps[0].push);
  CHECK(r.steps[0].push->start.x() < 0.0f);
  CHECK(r.steps[0].outcome->status == PushStatus::unreachable);
  for (int k : {1, 2}) {
    REQUIRE(r.steps[static_cast<std::size_t>(k)].push);
    CHECK(r.steps[static_cast<std::size_t>(k)].push->start.x() > 0.0f);
    CHECK(r.steps[static_cast<std::size_t>(k)].outcome->status == PushStatus::executed);
    const auto& checks = r.steps[static_cast<std::size_t>(k)].checks;
    REQUIRE(checks.size() == 2);
    CHECK(!checks[0].feasible);
    CHECK_THAT(checks[0].reason, Catch::Contains("not executed before"));
  }
  CHECK(r.pushes == 3);
  CHECK(r.executed == 2);
  // With avoidance off, A (the best candidate) is tried at every step.
  HalfReachable again;
  ex.settings.avoid_distance = -1.0f;
  const ExplorationResult r2 = ex.run(again);
  CHECK(again.refused == 3);
  CHECK(r2.executed == 0);
  CHECK_THROWS_AS(
      [&] {
        auto bad = ex;
        bad.settings.avoid_cos = 2.0f;
        bad.settings.validate();
      }(),
      Error);
}

namespace {
// A (-0.12), then A2 (-0.14, 2 cm behind A, the same way), then B (+0.12).
struct ThreePushes {
  std::vector<Push> candidates(const PushContext& ctx) const {
    std::vector<Push> out;
    if (ctx.pushes_done >= ctx.budget.total) return out;
    for (const float x : {-0.12f, -0.14f, 0.12f}) {
      Push p;
      p.start = Vec3(x, 0.0f, 0.02f);
      p.direction = Vec3(x < 0.0f ? 1.0f : -1.0f, 0.0f, 0.0f);
      p.distance = 0.02f;
      p.object = -1;
      out.push_back(p);
    }
    return out;
  }
};
static_assert(InteractionStrategy<ThreePushes>);
// Moves every start left of x = -0.095 forward to x = -0.095 (as a clearance check moves a start
// off an obstacle): A is sent 2.5 cm from where it was proposed, and A2 is sent exactly where A was.
struct ClampLeft {
  FeasibilityResult check(const Push& p, const PushContext&) const {
    FeasibilityResult r;
    r.feasible = true;
    r.push = p;
    if (p.start.x() < -0.095f) {
      r.shifted = -0.095f - p.start.x();
      r.push.start.x() = -0.095f;
      r.reason = "moved";
    }
    return r;
  }
};
static_assert(PushChecker<ClampLeft>);
}  // namespace

TEST_CASE("explorer: a failed push is not chosen again after the checker moved it", "[explorer]") {
  HalfReachable world;
  InteractiveExplorer<CentreFieldShape, PassthroughScale, RadialExpFusion, ThreePushes, ClampLeft> ex;
  ex.fusion.settings.lambda = 1.0f;
  ex.scale.settings.uncertainty = 0.0f;
  ex.settings.map.grid.width = ex.settings.map.grid.height = kMapPixels;
  ex.settings.map.grid.resolution = 0.004f;
  ex.settings.budget.threshold = 0.0f;
  ex.settings.budget.total = 3;
  const ExplorationResult r = ex.run(world);
  REQUIRE(r.steps.size() == 4);
  CHECK(world.refused == 1);  // only the first push; before the fix A was sent again at every step
  REQUIRE(r.steps[0].push);
  CHECK(r.steps[0].push->start.x() == Approx(-0.095f));
  for (int k : {1, 2}) {
    const ExplorationStep& s = r.steps[static_cast<std::size_t>(k)];
    REQUIRE(s.push);
    CHECK(s.push->start.x() == Approx(0.12f));
    REQUIRE(s.checks.size() == 3);
    CHECK_THAT(s.checks[0].reason, Catch::Contains("not executed before"));  // A as proposed
    CHECK_FALSE(s.checks[1].feasible);                                       // A2, moved onto the push that failed
    CHECK_THAT(s.checks[1].reason, Catch::Contains("checked push was not executed before"));
  }
  CHECK(r.executed == 2);
}

}  // namespace explorer_test
