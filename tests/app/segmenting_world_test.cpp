#include "clutterest_app/segmenting_world.hpp"

#include "clutterest_app/processed_world.hpp"

#include <catch2/catch.hpp>

#include "clutterest/explore/scripted_world.hpp"

using namespace clutterest;

namespace {
// Renumbers the world's ids (1, 2, 3 -> 30, 20, 10) and drops object 2: a segmenter whose ids
// have nothing to do with the world's, and that misses one object.
struct Renumber {
  InstanceMask operator()(const Observation& obs) const {
    InstanceMask m = obs.mask;
    for (std::uint16_t& id : m.data) id = id == 1 ? 30 : id == 3 ? 10 : 0;
    return m;
  }
};
}  // namespace

TEST_CASE("segmenting world: the explorer sees the segmenter's ids, scoring maps them back", "[app][segmentation]") {
  ScriptedWorld scripted({ScriptedObject::box({-0.15f, 0.0f}, {0.05f, 0.07f, 0.1f}),
                          ScriptedObject::box({0.0f, 0.15f}, {0.06f, 0.06f, 0.05f}),
                          ScriptedObject::cylinder({0.15f, -0.1f}, 0.07f, 0.12f)});
  const Observation truth = scripted.observe();
  clutterest_app::SegmentingWorld<ScriptedWorld, Renumber> world(scripted, Renumber{});
  const Observation seen = world.observe();
  REQUIRE(world.object_of_segment.size() == 1);
  CHECK(world.object_of(0, 30) == 1);
  CHECK(world.object_of(0, 10) == 3);
  CHECK(world.object_of(0, 20) == 0);  // no such segment
  CHECK(world.object_of(0, 31) == 0);  // out of range
  for (std::size_t i = 0; i < truth.mask.data.size(); ++i) {
    const std::uint16_t t = truth.mask.data[i], s = seen.mask.data[i];
    CHECK(s == (t == 1 ? 30 : t == 3 ? 10 : 0));
  }
  CHECK(seen.depth.data == truth.depth.data);
  CHECK_THROWS_WITH(world.object_of(1, 30), Catch::Contains("no observation 1"));
}

TEST_CASE("segmenting world: a segment overlapping two objects maps to the one it covers by IoU >= 0.5",
          "[app][segmentation]") {
  ScriptedWorld scripted({ScriptedObject::box({-0.05f, 0.0f}, {0.08f, 0.08f, 0.1f}),
                          ScriptedObject::box({0.2f, 0.0f}, {0.02f, 0.02f, 0.05f})});
  // One segment for the whole scene: its IoU with the big box is its area share, < 1 but >= 0.5;
  // with the small one far below.
  auto merge_all = [](const Observation& obs) {
    InstanceMask m = obs.mask;
    for (std::uint16_t& id : m.data) id = id ? 7 : 0;
    return m;
  };
  clutterest_app::SegmentingWorld<ScriptedWorld, decltype(merge_all)> world(scripted, merge_all);
  (void)world.observe();
  CHECK(world.object_of(0, 7) == 1);
}

TEST_CASE("processed world: a noisy frame is completed, then smoothed, inside its own masks, the truth passes through",
          "[app][segmentation]") {
  ScriptedWorld scripted({ScriptedObject::box({-0.1f, 0.0f}, {0.12f, 0.12f, 0.1f}),
                          ScriptedObject::box({0.12f, 0.05f}, {0.08f, 0.08f, 0.05f})});
  // A world whose frames lose a pixel block inside box 1 and carry a ripple on every object pixel.
  struct Lossy {
    ScriptedWorld& inner;
    Observation observe() {
      Observation o = inner.observe();
      int lost = 0;
      for (std::size_t i = 0; i < o.depth.data.size(); ++i) {
        if (o.mask.data[i] == 0) continue;
        o.depth.data[i] += (i % 2 ? 0.002f : -0.002f);
        const int u = static_cast<int>(i % static_cast<std::size_t>(o.depth.width));
        if (o.mask.data[i] == 1 && u % 40 == 0 && lost < 30) o.depth.data[i] = 0.0f, ++lost;
      }
      return o;
    }
    PushOutcome execute(const Push& p) { return inner.execute(p); }
  } lossy{scripted};
  Lossy again{scripted};
  const Observation raw = again.observe();
  const DepthProcessing p = DepthProcessing::for_sensor(true, -1, true);
  REQUIRE(p.filter);
  CHECK(p.filter->radius == 4);  // the noisy sensor's default
  REQUIRE(p.completion);
  clutterest_app::ProcessedWorld<Lossy> world{lossy, p};
  const Observation seen = world.observe();
  Observation expected = raw;
  DepthCompletionStats st;
  (*p.completion)(expected.depth, expected.mask, &st);
  CHECK(st.filled > 0);
  expected.depth = (*p.filter)(expected.depth, expected.mask);
  CHECK(seen.depth.data == expected.depth.data);
  CHECK(seen.mask.data == raw.mask.data);
  int changed = 0;
  for (std::size_t i = 0; i < raw.depth.data.size(); ++i) changed += seen.depth.data[i] != raw.depth.data[i];
  CHECK(changed > 100);
  CHECK(DepthProcessing::for_sensor(false, -1, false).empty());  // exact depth: nothing
  CHECK(DepthProcessing::for_sensor(false, 2, false).filter->radius == 2);
  CHECK_THROWS_AS(DepthProcessing::for_sensor(true, 40, false), Error);
}
