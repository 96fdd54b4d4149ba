#include <catch2/catch.hpp>

#include <limits>

#include "clutterest/core/error.hpp"
#include "clutterest/estimate/passthrough.hpp"
#include "clutterest/explore/explorer.hpp"
#include "clutterest/interaction/uncertainty_guided.hpp"
#include "clutterest/uncertainty/fusion.hpp"
#include "clutterest/uncertainty/map.hpp"
#include "clutterest/sensing/hidden_extent.hpp"

using namespace clutterest;

namespace {
// A 40 x 20 top-down camera 1 m above the table, 100 px focal length: one pixel is 9.5 mm at
// depth 0.95 (the object's top, 5 cm above the table). Object 1 fills columns [5, 14] of every
// row; columns [15, 15 + occluder_width) show object 2 at depth `occluder_depth`; the rest the
// table at depth 1.
Observation scene(int occluder_width, float occluder_depth) {
  Observation o;
  o.camera = Camera::top_down();
  o.camera.intrinsics.width = 40;
  o.camera.intrinsics.height = 20;
  o.camera.intrinsics.fx = o.camera.intrinsics.fy = 100.0f;
  o.camera.intrinsics.cx = 19.5f;
  o.camera.intrinsics.cy = 9.5f;
  o.depth = DepthImage(40, 20, 1.0f);
  o.mask = InstanceMask(40, 20, 0);
  for (int v = 0; v < 20; ++v) {
    for (int u = 5; u < 15; ++u) o.depth(u, v) = 0.95f, o.mask(u, v) = 1;
    for (int u = 15; u < 15 + occluder_width; ++u) o.depth(u, v) = occluder_depth, o.mask(u, v) = 2;
  }
  return o;
}
HiddenExtentSettings every_pixel(float reach) {
  HiddenExtentSettings s;
  s.reach = reach;
  s.stride = 1;
  return s;
}
}  // namespace

TEST_CASE("hidden extent: the rim against a nearer occluder and the extent within reach", "[hidden_extent]") {
  const Observation o = scene(25, 0.90f);
  // reach 25 mm: column 16 (19 mm at the same row, 21.2 mm one row off) is reached, column 17
  // (28.5 mm) is not.
  const HiddenExtent he = hidden_extent(o, 1, every_pixel(0.025f));
  CHECK(he.pixels == 200);
  CHECK(he.boundary == 40);  // columns 5 and 14 border the table and the occluder
  CHECK(he.rim == 20);       // only column 14 borders a nearer surface
  CHECK(he.rim_fraction() == Approx(0.5));
  CHECK(he.reached == 40);
  REQUIRE(he.top.cols() == 40);
  for (Eigen::Index i = 0; i < he.top.cols(); ++i) {
    CHECK(he.top(2, i) == Approx(0.05f).margin(1e-5));  // the top continued at the rim's height
    // x of columns 15 and 16 at depth 0.95: (u - 19.5) / 100 * 0.95
    const float x = he.top(0, i);
    CHECK((x == Approx((15 - 19.5f) * 0.0095f).margin(1e-5) || x == Approx((16 - 19.5f) * 0.0095f).margin(1e-5)));
  }
  // The object itself (id 2) seen from its side has no occluded rim: object 1 is farther.
  CHECK(hidden_extent(o, 2, every_pixel(0.025f)).rim == 0);
}

TEST_CASE("hidden extent: never into observed free space, never under a lower neighbour", "[hidden_extent]") {
  // A one-column occluder, then the table: the camera saw past column 16, the extent stops at 15.
  const HiddenExtent narrow = hidden_extent(scene(1, 0.90f), 1, every_pixel(0.2f));
  CHECK(narrow.rim == 20);
  CHECK(narrow.reached == 20);
  // A neighbour lower than the object (farther from the camera) hides nothing of it.
  const HiddenExtent lower = hidden_extent(scene(25, 0.97f), 1, every_pixel(0.2f));
  CHECK(lower.rim == 0);
  CHECK(lower.reached == 0);
  CHECK(lower.top.cols() == 0);
  // Within the margin (2 mm nearer, margin 4 mm) the neighbour is not an occluder either.
  CHECK(hidden_extent(scene(25, 0.948f), 1, every_pixel(0.2f)).rim == 0);
  // stride 2 keeps the points of even columns and rows only: column 16 of 10 even rows.
  HiddenExtentSettings s = every_pixel(0.025f);
  s.stride = 2;
  const HiddenExtent sparse = hidden_extent(scene(25, 0.90f), 1, s);
  CHECK(sparse.reached == 40);
  CHECK(sparse.top.cols() == 10);
}

TEST_CASE("hidden extent: hidden_prism and concat_shapes add the extent as a prism with its uncertainty",
          "[hidden_extent]") {
  const Observation o = scene(25, 0.90f);
  ShapeEstimate shape;
  shape.points.resize(3, 2);
  shape.points.col(0) = Vec3(-0.1f, 0.0f, 0.05f);
  shape.points.col(1) = Vec3(-0.1f, 0.0f, 0.001f);
  shape.uncertainty = Scalars::Constant(2, 0.1f);
  const ShapeEstimate h = hidden_prism(hidden_extent(o, 1, every_pixel(0.025f)), 0.001f, 0.9f);
  REQUIRE(h.points.cols() == 80);
  shape = concat_shapes(shape, h);
  REQUIRE(shape.points.cols() == 82);
  CHECK(shape.uncertainty[0] == 0.1f);
  for (Eigen::Index i = 2; i < 42; ++i) CHECK(shape.points(2, i) == Approx(0.05f).margin(1e-5));
  for (Eigen::Index i = 42; i < 82; ++i) {
    CHECK(shape.points(2, i) == 0.001f);  // the shape's lowest point
    CHECK(shape.points(0, i) == shape.points(0, i - 40));
  }
  for (Eigen::Index i = 2; i < 82; ++i) CHECK(shape.uncertainty[i] == 0.9f);
  // Nothing hidden: an empty prism.
  CHECK(hidden_prism(hidden_extent(scene(25, 0.97f), 1, every_pixel(0.025f)), 0.001f, 0.9f).points.cols() == 0);
}

TEST_CASE("hidden extent: bad inputs are refused", "[hidden_extent]") {
  Observation o = scene(25, 0.90f);
  CHECK_THROWS_AS(hidden_extent(o, 0, {}), Error);
  HiddenExtentSettings bad;
  bad.reach = -1.0f;
  CHECK_THROWS_AS(hidden_extent(o, 1, bad), Error);
  bad = {};
  bad.stride = 0;
  CHECK_THROWS_AS(hidden_extent(o, 1, bad), Error);
  o.mask = InstanceMask(10, 10, 0);
  CHECK_THROWS_WITH(hidden_extent(o, 1, {}), Catch::Contains("mask size"));
  const HiddenExtent he = hidden_extent(scene(25, 0.9f), 1, {});
  CHECK_THROWS_AS(hidden_prism(he, 0.0f, 1.5f), Error);
  CHECK_THROWS_AS(hidden_prism(he, std::numeric_limits<float>::quiet_NaN(), 0.5f), Error);
}

TEST_CASE("hidden extent: the explorer joins it to the shape or keeps it for the map by the rim share",
          "[hidden_extent]") {
  // The object's observed top (every pixel of object 1) as its estimate; its rim share is 0.5.
  const Observation o = scene(25, 0.90f);
  InteractiveExplorer<PassthroughShape, PassthroughScale, RadialExpFusion, UncertaintyGuidedPush> ex;
  ex.shape.settings.mirror = false;
  ex.settings.hidden.reach = 0.025f;
  ex.settings.hidden.stride = 1;
  std::vector<ObjectEstimate> objs = ex.segment(o);
  REQUIRE(objs.size() == 2);
  REQUIRE(objs[0].instance == 1);
  std::vector<ObjectEstimate> joined = objs, kept = objs, off = objs;
  ex.settings.join_hidden_min_rim = 0.5f;  // 0.5 >= 0.5: amodal completion
  ex.complete(joined, {0, 1}, o);
  ex.settings.join_hidden_min_rim = 0.6f;  // the map's only
  ex.complete(kept, {0, 1}, o);
  std::vector<ObjectEstimate> never = objs;
  ex.settings.join_hidden_min_rim.reset();  // unset: never part of the shape
  ex.complete(never, {0, 1}, o);
  ex.settings.join_hidden_min_rim = 1.5f;
  std::vector<ObjectEstimate> bad = objs;
  CHECK_THROWS_WITH(ex.complete(bad, {0, 1}, o), Catch::Contains("join_hidden_min_rim"));
  ex.settings.join_hidden_min_rim = 0.3f;
  ex.settings.extend_hidden = false;
  ex.complete(off, {0, 1}, o);
  const Eigen::Index seen = off[0].shape.points.cols();
  REQUIRE(seen == 200);
  CHECK(joined[0].shape.points.cols() == seen + 80);
  CHECK(joined[0].hidden.cols() == 0);
  CHECK(kept[0].shape.points.cols() == seen);
  REQUIRE(kept[0].hidden.cols() == 80);
  CHECK(kept[0].hidden_fused.size() == 80);
  CHECK(never[0].shape.points.cols() == seen);
  CHECK(never[0].hidden == kept[0].hidden);
  // One fusion over the object with its extent, split: the same values either way.
  CHECK(kept[0].fused.isApprox(joined[0].fused.head(seen)));
  CHECK(kept[0].hidden_fused.isApprox(joined[0].fused.tail(80)));
  CHECK(kept[0].hidden == joined[0].shape.points.rightCols(80));
  // Object 2 has no occluded rim: nothing is added to it.
  CHECK(kept[1].hidden.cols() == 0);
  CHECK(kept[1].shape.points.cols() == off[1].shape.points.cols());

  // The map sees the kept extent: object 1's footprint grows over the occluder, its mean rises.
  MapBuilder::Settings ms;
  ms.grid.resolution = 0.004f;
  ms.grid.width = ms.grid.height = 100;
  ms.grid.x_min = -0.2f;
  ms.grid.y_max = 0.2f;
  const MapBuilder b{ms};
  const UncertaintyMap with = b.uncertainty(kept, b.heights(o, kept));
  const UncertaintyMap without = b.uncertainty(off, b.heights(o, off));
  CHECK(with.objects[0].pixels.size() > without.objects[0].pixels.size());
  CHECK(with.objects[0].mean > without.objects[0].mean + 0.1f);
  CHECK(with.objects[0].max > 0.9f);  // U_shape 1, unseen
  CHECK(with.objects[1].mean == without.objects[1].mean);
}
