#include "clutterest/interaction/choice.hpp"

#include <catch2/catch.hpp>

#include "clutterest/interaction/random_push.hpp"
#include "clutterest/interaction/uncertainty_guided.hpp"
#include "clutterest/refine/optimizers.hpp"
#include "clutterest/uncertainty/fusion.hpp"
#include "test_scene.hpp"

using namespace clutterest;
using test_scene::Scene;
using test_scene::square;

namespace {
using Strategy = StrategyChoice<NoPush, UncertaintyGuidedPush, RandomPush>;
using Checker = CheckerChoice<HeightMapClearance, WorkspaceClip>;
static_assert(InteractionStrategy<Strategy>);
static_assert(PushChecker<Checker>);
static_assert(PushChecker<CheckerSequence<Checker, KeepOutDisk>>);
static_assert(UncertaintyFusion<FusionChoice<RadialExpFusion, LinearFusion, MaxFusion>>);
static_assert(CompactableOptimizer<OptimizerChoice<AdamOptimizer, GradientDescent, MomentumDescent>>);

Scene two_objects() {
  Scene s;
  s.estimates.push_back(square(100, 100, 10, [](int i, int) { return 0.3f + 0.01f * i; }));
  s.estimates.push_back(square(300, 200, 10, [](int i, int j) { return 0.4f + 0.02f * i + 0.001f * j; }));
  s.build();
  return s;
}

bool same_pushes(const std::vector<Push>& a, const std::vector<Push>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].object != b[i].object || a[i].start != b[i].start || a[i].direction != b[i].direction ||
        a[i].distance != b[i].distance)
      return false;
  return true;
}
}  // namespace

namespace {
struct Alpha {
  static constexpr std::string_view name = "alpha";
  static constexpr std::string_view label = "the alpha policy";
  int k = 1;
  static std::vector<Preset<Alpha>> presets() {
    return {{"alpha-3", "alpha with k = 3", [](Alpha& a) { a.k = 3; }},
            {"alpha-5", "alpha with k = 5", [](Alpha& a) { a.k = 5; }}};
  }
};
struct Beta {  // no label, no presets
  static constexpr std::string_view name = "beta";
};
}  // namespace

TEST_CASE("choice: presets are names of their own, after their policy, in every derived list", "[choice]") {
  using C = Choice<Beta, Alpha>;
  const std::vector<ChoiceEntry> e = C::entries();
  REQUIRE(e.size() == 4);
  CHECK(C::flags() == std::vector<std::string>{"beta", "alpha", "alpha-3", "alpha-5"});
  CHECK(C::names() == "beta, alpha, alpha-3 or alpha-5");
  CHECK(C::help() == "beta, alpha (the alpha policy), alpha-3 (alpha with k = 3), alpha-5 (alpha with k = 5)");
  CHECK(e[0].label == "beta");  // the name when no label is declared
  CHECK((e[2].policy == "alpha" && e[2].index == 1 && e[2].preset));
  CHECK_FALSE(e[1].preset);
  CHECK(C("alpha").get<Alpha>().k == 1);
  const C c("alpha-5");
  CHECK(c.get<Alpha>().k == 5);
  CHECK(c.name() == "alpha");  // the policy's name
  CHECK(C("alpha-3").get<Alpha>().k == 3);
  CHECK_THROWS_WITH(C("alpha-4"), Catch::Contains("unknown policy 'alpha-4'") &&
                                      Catch::Contains("expected beta, alpha, alpha-3 or alpha-5"));
}

TEST_CASE("choice: by name, the accepted names in the error, the chosen policy's settings", "[choice]") {
  CHECK(Strategy::flags() == std::vector<std::string>{"none", "guided", "guided-fig4", "guided-random-aim",
                                                      "random-target", "random-target-fig4", "random-target-random-aim",
                                                      "guided-exposure-aim", "random", "random-region"});
  CHECK(Strategy("random").name() == "random");
  CHECK(Strategy().name() == "none");  // the first alternative by default
  CHECK_THROWS_WITH(Strategy("guidd"), Catch::Contains("unknown policy 'guidd'") &&
                                           Catch::Contains("expected none, guided, guided-fig4") &&
                                           Catch::Contains("random or random-region"));
  Strategy s("guided");
  CHECK(s.holds<UncertaintyGuidedPush>());
  s.get<UncertaintyGuidedPush>().settings.distance = 0.05f;
  CHECK(std::get<UncertaintyGuidedPush>(s.policy).settings.distance == 0.05f);
  CHECK_THROWS_WITH(s.get<RandomPush>(), Catch::Contains("'guided' is chosen, not 'random'"));
}

TEST_CASE("choice: a strategy choice gives exactly the chosen strategy's candidates", "[choice]") {
  const Scene s = two_objects();
  const PushContext ctx = s.context(0, PushBudget{}, 7);
  CHECK(Strategy("none").candidates(ctx).empty());
  const std::vector<Push> guided = UncertaintyGuidedPush{}.candidates(ctx);
  REQUIRE(guided.size() == 2);
  CHECK(same_pushes(Strategy("guided").candidates(ctx), guided));
  CHECK(same_pushes(Strategy("random").candidates(ctx), RandomPush{}.candidates(ctx)));
  CHECK_FALSE(same_pushes(guided, RandomPush{}.candidates(ctx)));
}

TEST_CASE("choice: the keep-out disk and a checker sequence", "[choice]") {
  const Scene s = two_objects();
  const PushContext ctx = s.context();
  KeepOutDisk k;
  k.settings.centre = Vec2(0.0f, 0.0f);
  k.settings.radius = 0.1f;
  Push p;  // from (-0.2, 0.05) along +x for 0.4 m: passes 0.05 m from the centre
  p.start = Vec3(-0.2f, 0.05f, 0.02f);
  p.direction = Vec3::UnitX();
  p.distance = 0.4f;
  CHECK(k.distance(p) == Approx(0.05f));
  CHECK_FALSE(k.check(p, ctx).feasible);
  p.distance = 0.1f;  // ends at (-0.1, 0.05): sqrt(0.01 + 0.0025) from the centre
  CHECK(k.distance(p) == Approx(std::sqrt(0.0125f)));
  CHECK(k.check(p, ctx).feasible);
  k.settings.radius = 0.0f;
  p.distance = 0.4f;
  CHECK(k.check(p, ctx).feasible);

  // The workspace clip shortens a push leaving the table; the keep-out then sees the clipped one.
  CheckerSequence<WorkspaceClip, KeepOutDisk> seq;
  seq.then.settings.centre = Vec2(0.45f, 0.0f);
  seq.then.settings.radius = 0.04f;
  Push q;
  q.start = Vec3(0.3f, 0.0f, 0.02f);
  q.direction = Vec3::UnitX();
  q.distance = 0.3f;  // clipped at x = 0.5
  const FeasibilityResult clipped = WorkspaceClip{}.check(q, ctx);
  REQUIRE(clipped.clipped);
  const FeasibilityResult r = seq.check(q, ctx);
  CHECK_FALSE(r.feasible);  // the clipped push still ends past x = 0.41
  CHECK(r.reason.find("clipped") != std::string::npos);
  seq.then.settings.centre = Vec2(0.3f, 0.3f);
  const FeasibilityResult ok = seq.check(q, ctx);
  CHECK(ok.feasible);
  CHECK(ok.clipped);
  CHECK(ok.push.distance == clipped.push.distance);
}

TEST_CASE("choice: a fusion choice equals the chosen fusion", "[choice]") {
  ShapeEstimate shape;
  shape.points = Cloud::Random(3, 50);
  shape.uncertainty = (Scalars::Random(50).array() * 0.5f + 0.5f).matrix();
  ScaleEstimate scale;
  scale.uncertainty = 0.3f;
  scale.factors = Vec3(0.1f, 0.08f, 0.05f);
  using Fusion = FusionChoice<RadialExpFusion, LinearFusion, MaxFusion>;
  CHECK(Fusion("radial-exp").fuse(shape, scale) == RadialExpFusion{}.fuse(shape, scale));
  CHECK(Fusion("linear").fuse(shape, scale) == LinearFusion{}.fuse(shape, scale));
  CHECK(Fusion("max").fuse(shape, scale) == MaxFusion{}.fuse(shape, scale));
  CHECK_FALSE(Fusion("max").fuse(shape, scale) == LinearFusion{}.fuse(shape, scale));
}

TEST_CASE("choice: an optimiser choice steps and compacts exactly as the chosen optimiser", "[choice]") {
  using Optimizer = OptimizerChoice<AdamOptimizer, GradientDescent, MomentumDescent>;
  auto run = [](const auto& opt) {
    Cloud x = Cloud::Random(3, 8);
    auto state = opt.init(x);
    for (int it = 0; it < 5; ++it) {
      const Cloud g = 2.0f * x + Cloud::Constant(3, x.cols(), 0.1f * static_cast<float>(it));
      opt.step(state, x, g);
      if (it == 2) {
        opt.compact(state, {1, 4, 6});
        Cloud kept(3, 3);
        kept << x.col(1), x.col(4), x.col(6);
        x = kept;
      }
    }
    return x;
  };
  std::srand(3);
  const Cloud adam = run(AdamOptimizer{});
  std::srand(3);
  CHECK(run(Optimizer("adam")) == adam);
  std::srand(3);
  const Cloud momentum = run(MomentumDescent{});
  std::srand(3);
  CHECK(run(Optimizer("momentum")) == momentum);
  std::srand(3);
  const Cloud gd = run(GradientDescent{});
  std::srand(3);
  CHECK(run(Optimizer("gd")) == gd);
  CHECK_FALSE(gd == adam);

  Optimizer adam_choice("adam"), gd_choice("gd");
  Cloud x = Cloud::Zero(3, 2);
  auto state = gd_choice.init(x);
  CHECK_THROWS_WITH(adam_choice.step(state, x, x), Catch::Contains("made by another optimiser"));
}

namespace {
// A strategy that does not say how its candidates depend on the threshold: a StrategyChoice does
// not take it (the programs' choice could not replay it by the right rule).
struct Undeclared {
  [[maybe_unused]] static constexpr std::string_view name = "undeclared";  // read by the concepts only
  std::vector<Push> candidates(const PushContext&) const { return {}; }
};
template <class... Ts>
concept ChoosableStrategies = requires {
  typename StrategyChoice<Ts...>;
};
}  // namespace

TEST_CASE("strategy choice: every strategy declares its threshold dependence, the choice reports the chosen one's",
          "[choice]") {
  STATIC_REQUIRE(InteractionStrategy<Undeclared>);
  STATIC_REQUIRE_FALSE(DeclaresThresholdDependence<Undeclared>);
  STATIC_REQUIRE_FALSE(ChoosableStrategies<NoPush, Undeclared>);
  STATIC_REQUIRE(ChoosableStrategies<NoPush, RandomPush>);
  CHECK(Strategy("none").threshold_dependence() == ThresholdDependence::independent);
  CHECK(Strategy("guided").threshold_dependence() == ThresholdDependence::sorted_prefix);
  CHECK(Strategy("random").threshold_dependence() == ThresholdDependence::independent);
  UncertaintyGuidedPush random_order;
  random_order.settings.target = UncertaintyGuidedPush::Target::random;
  CHECK(Strategy(random_order).threshold_dependence() == ThresholdDependence::dependent);
  RandomPush uncertain_only;
  uncertain_only.settings.only_uncertain = true;
  CHECK(Strategy(uncertain_only).threshold_dependence() == ThresholdDependence::dependent);
}
