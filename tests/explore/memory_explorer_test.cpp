#include "clutterest/explore/memory_explorer.hpp"

#include <catch2/catch.hpp>

#include <set>

#include "clutterest/estimate/passthrough.hpp"
#include "clutterest/explore/scripted_world.hpp"
#include "clutterest/interaction/memory_strategy.hpp"
#include "clutterest/interaction/uncertainty_guided.hpp"
#include "memory_fixtures.hpp"

namespace memory_explorer_test {  // its own: a unity batch holds other files with helpers of the same names
using namespace clutterest;
using memory_test::ReferenceRegistration;

namespace {
// As in explorer_test: U_shape falls with the distance from the workspace centre.
struct CentreFieldShape {
  ShapeEstimate estimate(const Cloud& partial, const ObjectFrame&, const ScaleEstimate&, std::uint64_t) const {
    ShapeEstimate s;
    s.points = partial;
    s.uncertainty.resize(partial.cols());
    for (Eigen::Index i = 0; i < partial.cols(); ++i)
      s.uncertainty[i] = 0.6f * std::exp(-partial.col(i).head<2>().norm() / 0.05f);
    return s;
  }
};

ScriptedWorld cluster() {
  return ScriptedWorld({ScriptedObject::box({-0.05f, 0.0f}, {0.04f, 0.04f, 0.05f}),
                        ScriptedObject::box({0.05f, 0.0f}, {0.04f, 0.04f, 0.05f}, 0.3f),
                        ScriptedObject::cylinder({0.0f, 0.08f}, 0.05f, 0.06f)});
}

template <class Strategy>
using Explorer = MemoryExplorer<CentreFieldShape, PassthroughScale, RadialExpFusion, Strategy, HeightMapClearance,
                                ReferenceRegistration>;

template <class Strategy>
Explorer<Strategy> make_explorer(bool memory) {
  Explorer<Strategy> e;
  e.fusion.settings.lambda = 1.0f;
  e.scale.settings.uncertainty = 0.0f;
  e.memory.enabled = memory;
  return e;
}
}  // namespace

TEST_CASE("memory explorer with memory off is the paper's loop", "[memory_explorer]") {
  auto ex = make_explorer<UncertaintyGuidedPush>(false);
  ScriptedWorld a = cluster(), b = cluster();
  std::vector<MemoryUpdate> tracking;
  const ExplorationResult r = ex.run(a, NoStepCallback{}, &tracking);
  const ExplorationResult base = static_cast<const Explorer<UncertaintyGuidedPush>::Base&>(ex).run(b);
  CHECK(tracking.empty());
  REQUIRE(r.steps.size() == base.steps.size());
  CHECK(r.pushes == base.pushes);
  for (std::size_t k = 0; k < a.pushes.size(); ++k) CHECK(a.pushes[k].start == b.pushes[k].start);
  for (std::size_t s = 0; s < r.steps.size(); ++s)
    CHECK(r.steps[s].object_uncertainty == base.steps[s].object_uncertainty);
}

TEST_CASE("memory explorer tracks through pushes, accumulates views and respects budgets", "[memory_explorer]") {
  auto ex = make_explorer<UncertaintyGuidedPush>(true);
  ex.settings.budget.threshold = 0.0f;  // only budgets end the run
  ex.settings.keep_maps = false;
  ScriptedWorld w = cluster();
  w.settings.shuffle_ids = true;
  w.settings.seed = 5;
  std::vector<MemoryUpdate> tracking;
  const ExplorationResult r = ex.run(w, NoStepCallback{}, &tracking);
  REQUIRE(r.pushes >= 2);
  REQUIRE(tracking.size() == r.steps.size());
  CHECK(r.pushes <= 6);
  std::map<int, int> per_track;
  for (std::size_t s = 0; s < r.steps.size(); ++s) {
    const ExplorationStep& st = r.steps[s];
    // Three objects, three stable identities, although the mask ids are shuffled every frame.
    CHECK(std::set<int>(st.tracks.begin(), st.tracks.end()) == std::set<int>{0, 1, 2});
    for (const ViewAssociation& a : tracking[s].views) {
      INFO("step " << s << " track " << a.track << " " << to_string(a.kind) << " " << a.check.reason);
      CHECK((s == 0) == (a.kind == AssociationKind::created));
    }
    if (st.push) ++per_track[st.tracks[static_cast<std::size_t>(st.push->object)]];
    CHECK(st.heights.height.empty());  // keep_maps = false
  }
  for (const auto& [t, n] : per_track) CHECK(n <= ex.settings.budget.per_object);
  // The pushed objects' estimates use more than their current view: the accumulated cloud spans
  // the walls seen before and after the push.
  const ExplorationStep& last = r.last();
  Eigen::Index accumulated = 0;
  for (const auto& e : last.estimates) accumulated += e.partial.cols();
  CHECK(accumulated > 0);
  for (std::size_t i = 0; i < last.estimates.size(); ++i)
    CHECK(tracking.back().views[i].model_points == last.estimates[i].partial.cols());

  // Deterministic: the same world and settings give the same pushes and uncertainties.
  ScriptedWorld w2 = cluster();
  w2.settings.shuffle_ids = true;
  w2.settings.seed = 5;
  const ExplorationResult again = ex.run(w2);
  REQUIRE(again.steps.size() == r.steps.size());
  for (std::size_t k = 0; k < w.pushes.size(); ++k) CHECK(w.pushes[k].start == w2.pushes[k].start);
  for (std::size_t s = 0; s < r.steps.size(); ++s)
    CHECK(again.steps[s].object_uncertainty == r.steps[s].object_uncertainty);
}

TEST_CASE("memory explorer with the memory-guided strategy stops when nothing unseen is left", "[memory_explorer]") {
  auto ex = make_explorer<MemoryGuidedPush>(true);
  ScriptedWorld w = cluster();
  const ExplorationResult r = ex.run(w);
  CHECK(r.stop != StopReason::none);
  CHECK(r.pushes <= ex.settings.budget.total);
  // Every push went to an object with unseen uncertainty left.
  for (const auto& s : r.steps) {
    if (!s.push) continue;
    const std::vector<float> v = MemoryGuidedPush::unseen_values(s.uncertainty);
    CHECK(v[static_cast<std::size_t>(s.push->object)] > 0.0f);
  }
}

TEST_CASE("memory explorer validates its settings as the base loop does", "[memory_explorer]") {
  for (const bool memory : {false, true}) {
    INFO("memory " << memory);
    auto ex = make_explorer<UncertaintyGuidedPush>(memory);
    ex.settings.hidden_uncertainty = 2.0f;  // out of [0, 1]; only Settings::validate() reads it
    ScriptedWorld w = cluster();
    CHECK_THROWS_WITH(ex.run(w), Catch::Contains("hidden_uncertainty"));
    CHECK(w.pushes.empty());  // refused before any push
  }
}

}  // namespace memory_explorer_test
