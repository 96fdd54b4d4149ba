// RememberingSegmenter on synthetic frames: a scripted base segmenter and depth images of boxes
// on a table, where the right answer is known pixel by pixel.
#include "clutterest/sensing/remembering_segmenter.hpp"

#include <catch2/catch.hpp>

#include <deque>
#include <utility>

#include "clutterest/core/error.hpp"

using namespace clutterest;

namespace {

constexpr int kSize = 100;
constexpr float kTable = 1.0f;

/// Returns the masks it was given, one per call, in order.
struct ScriptedSegmenter {
  std::deque<InstanceMask> masks;
  InstanceMask operator()(const Observation&) {
    REQUIRE_FALSE(masks.empty());
    InstanceMask m = std::move(masks.front());
    masks.pop_front();
    return m;
  }
};
static_assert(Segmenter<RememberingSegmenter<ScriptedSegmenter>>);

struct Box {
  int u0, u1, v0, v1;  // [u0, u1) x [v0, v1)
  float depth;
  std::uint16_t id;  // the base's id of it, 0 = the base does not see it
};

struct Frame {
  Observation obs;
  InstanceMask base;
};

/// Boxes drawn in order (later ones in front); the base's mask gives each box its `id`.
Frame frame(const std::vector<Box>& boxes) {
  Frame f;
  f.obs.camera = Camera::top_down();
  f.obs.camera.intrinsics.width = f.obs.camera.intrinsics.height = kSize;
  f.obs.depth = DepthImage(kSize, kSize, kTable);
  f.base = InstanceMask(kSize, kSize, 0);
  for (const Box& b : boxes)
    for (int v = b.v0; v < b.v1; ++v)
      for (int u = b.u0; u < b.u1; ++u) f.obs.depth(u, v) = b.depth, f.base(u, v) = b.id;
  return f;
}

std::vector<InstanceMask> run(const std::vector<Frame>& frames, RememberingSegmenter<ScriptedSegmenter>& seg) {
  for (const Frame& f : frames) seg.base().masks.push_back(f.base);
  std::vector<InstanceMask> out;
  for (const Frame& f : frames) out.push_back(seg(f.obs));
  return out;
}

int count_id(const InstanceMask& m, std::uint16_t id) {
  int n = 0;
  for (std::uint16_t x : m.data) n += x == id;
  return n;
}

}  // namespace

TEST_CASE("RememberingSegmenter: two objects the base merges in an unchanged view are split as before", "[sensing]") {
  RememberingSegmenter<ScriptedSegmenter> seg;
  const Box a{10, 30, 10, 30, 0.90f, 1}, b{30, 50, 10, 30, 0.92f, 2};
  Box a2 = a, b2 = b;
  a2.id = b2.id = 1;  // merged
  const std::vector<InstanceMask> out = run({frame({a, b}), frame({a2, b2})}, seg);
  CHECK(out[0].data == frame({a, b}).base.data);  // first frame: the base's, by size (equal: id order)
  CHECK(out[1].data == out[0].data);
  CHECK(seg.last().split == 1);
  CHECK(seg.last().kept == 2);
  CHECK(seg.last().fresh == 0);
}

TEST_CASE("RememberingSegmenter: one surface the base had split and now unites stays one", "[sensing]") {
  RememberingSegmenter<ScriptedSegmenter> seg;
  const Box left{10, 30, 10, 30, 0.90f, 1}, right{30, 50, 10, 30, 0.90f, 2};  // one flat top, no depth step
  const Box whole{10, 50, 10, 30, 0.90f, 1};
  const std::vector<InstanceMask> out = run({frame({left, right}), frame({whole})}, seg);
  REQUIRE(out[0](15, 15) != out[0](45, 15));
  for (int u = 10; u < 50; ++u) CHECK(out[1](u, 15) == out[0](15, 15));
  CHECK(seg.last().split == 0);
  CHECK(seg.last().moved == 0);
  CHECK(seg.last().kept == 1);
}

TEST_CASE("RememberingSegmenter: ids stay with their objects when the base renumbers them", "[sensing]") {
  RememberingSegmenter<ScriptedSegmenter> seg;
  const Box a{10, 30, 10, 40, 0.90f, 1}, b{50, 70, 10, 30, 0.92f, 2}, c{10, 25, 60, 75, 0.95f, 0};
  Box a2 = a, b2 = b, c2 = c;
  a2.id = 3, b2.id = 1, c2.id = 2;  // renumbered, and c appears
  const std::vector<InstanceMask> out = run({frame({a, b, c}), frame({a2, b2, c2})}, seg);
  CHECK(out[1](15, 15) == out[0](15, 15));
  CHECK(out[1](55, 15) == out[0](55, 15));
  CHECK(out[1](12, 62) == 3);  // a new object: the next id
  CHECK(seg.last().fresh == 1);
  CHECK(seg.last().kept == 2);
}

TEST_CASE("RememberingSegmenter: a pushed object merged with the one it now touches is split off", "[sensing]") {
  RememberingSegmenter<ScriptedSegmenter> seg;
  const Box a{10, 30, 10, 30, 0.90f, 1}, b{60, 80, 10, 30, 0.92f, 2};
  const Box a_moved{40, 60, 10, 30, 0.90f, 1}, b_merged{60, 80, 10, 30, 0.92f, 1};
  const std::vector<InstanceMask> out = run({frame({a, b}), frame({a_moved, b_merged})}, seg);
  const std::uint16_t ida = out[0](15, 15), idb = out[0](65, 15);
  REQUIRE(ida != idb);
  // The part farther than boundary_px (3) from b's previous pixels seeds a, b's unchanged pixels
  // seed b; grown over smooth depth first, they meet at the depth step: the true boundary.
  for (int v = 10; v < 30; ++v)
    for (int u = 40; u < 80; ++u) CHECK(out[1](u, v) == (u < 60 ? ida : idb));
  CHECK(count_id(out[1], 0) == kSize * kSize - 40 * 20);
  CHECK(seg.last().moved == 1);
}

TEST_CASE("RememberingSegmenter: surface revealed by an occluder that left is not split off", "[sensing]") {
  // a lies on b's left half; then a is pushed away (or off the table) and b is seen whole.
  const Box b{10, 50, 10, 30, 0.95f, 2}, a{10, 25, 10, 30, 0.90f, 1};
  Box b_whole = b;
  b_whole.id = 1;
  SECTION("the occluder is elsewhere: it keeps its id") {
    RememberingSegmenter<ScriptedSegmenter> seg;
    const Box a_away{70, 85, 10, 30, 0.90f, 2};
    const std::vector<InstanceMask> out = run({frame({b, a}), frame({b_whole, a_away})}, seg);
    for (int u = 10; u < 50; ++u) CHECK(out[1](u, 20) == out[0](40, 20));
    CHECK(out[1](75, 20) == out[0](15, 20));
    CHECK(seg.last().adopted == 1);
    CHECK(seg.last().moved == 0);
  }
  SECTION("the occluder is gone: the revealed part (farther from the camera) stays with b") {
    RememberingSegmenter<ScriptedSegmenter> seg;
    const std::vector<InstanceMask> out = run({frame({b, a}), frame({b_whole})}, seg);
    for (int u = 10; u < 50; ++u) CHECK(out[1](u, 20) == out[0](40, 20));
    CHECK(seg.last().moved == 0);
    CHECK(seg.last().fresh == 0);
  }
}

TEST_CASE("RememberingSegmenter: an object the base dropped keeps its unchanged pixels", "[sensing]") {
  RememberingSegmenter<ScriptedSegmenter> seg;
  const Box a{10, 30, 10, 30, 0.90f, 1}, b{50, 70, 10, 30, 0.92f, 2};
  Box b_dropped = b;
  b_dropped.id = 0;
  const std::vector<InstanceMask> out = run({frame({a, b}), frame({a, b_dropped})}, seg);
  CHECK(out[1].data == out[0].data);
  CHECK(seg.last().restored == 1);
  // Too few pixels left unchanged: not restored (b moved, its old place is table now).
  RememberingSegmenter<ScriptedSegmenter> seg2;
  const std::vector<InstanceMask> out2 = run({frame({a, b}), frame({a})}, seg2);
  CHECK(count_id(out2[1], out2[0](55, 15)) == 0);
  CHECK(seg2.last().restored == 0);
}

TEST_CASE("RememberingSegmenter: a new camera starts afresh, and bad input is refused", "[sensing]") {
  RememberingSegmenter<ScriptedSegmenter> seg;
  const Box a{10, 30, 10, 30, 0.90f, 1}, b{30, 50, 10, 30, 0.92f, 2};
  Box a2 = a, b2 = b;
  a2.id = b2.id = 1;
  Frame moved_camera = frame({a2, b2});
  moved_camera.obs.camera.camera_to_world.translation().x() += 0.01f;
  const std::vector<InstanceMask> out = run({frame({a, b}), moved_camera}, seg);
  CHECK(out[1].data == moved_camera.base.data);  // the base's merge stands: nothing to compare with
  CHECK(seg.last().split == 0);
  CHECK(seg.last().fresh == 1);

  Frame small = frame({a});
  seg.base().masks.push_back(InstanceMask(10, 10, 0));
  CHECK_THROWS_WITH(seg(small.obs), Catch::Contains("the base's mask is 10 x 10"));
  RememberingSegmenterSettings bad;
  bad.part_size_ratio = 0.5f;
  CHECK_THROWS_WITH(RememberingSegmenter<ScriptedSegmenter>({}, bad), Catch::Contains("part_size_ratio"));
  bad = {};
  bad.stable_depth = -1.0f;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("stable_depth"));
}
