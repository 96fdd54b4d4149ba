#include "clutterest/uncertainty/memory_map.hpp"

#include <catch2/catch.hpp>

#include "../interaction/test_scene.hpp"

using namespace clutterest;
using test_scene::Scene;
using test_scene::square;

namespace {
// Two 10 x 10 pixel objects; object 2 is hidden (not seen now) except where `hidden` says.
Scene two_objects() {
  Scene s;
  s.estimates.push_back(square(100, 100, 10, [](int i, int j) { return 0.01f * static_cast<float>(i + j); }));
  s.estimates.push_back(square(130, 100, 10, [](int i, int) { return 0.3f + 0.02f * static_cast<float>(i); }));
  s.build({2});  // object 2 unseen now
  return s;
}

// Remembered surface: object k's points at the pixel centres of columns [c0, c1) of its square,
// seen in `views` views.
RememberedSurface remembered_columns(const ObjectEstimate& e, int c0, int c1, std::uint16_t views) {
  RememberedSurface r;
  std::vector<Vec3> pts;
  for (Eigen::Index i = 0; i < e.shape.points.cols(); ++i) {
    const int col = static_cast<int>(i % 10);
    if (col >= c0 && col < c1) pts.push_back(e.shape.points.col(i));
  }
  r.points.resize(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) r.points.col(static_cast<Eigen::Index>(i)) = pts[i];
  r.views.assign(pts.size(), views);
  return r;
}

void check_same(const UncertaintyMap& a, const UncertaintyMap& b) {
  // (Boolean checks: Catch would print every pixel of a failing image.)
  CHECK((a.uncertainty.data == b.uncertainty.data));
  CHECK((a.owner.data == b.owner.data));
  REQUIRE(a.objects.size() == b.objects.size());
  for (std::size_t k = 0; k < a.objects.size(); ++k) {
    CHECK((a.objects[k].pixels == b.objects[k].pixels));
    CHECK((a.objects[k].uncertainty == b.objects[k].uncertainty));
    CHECK((a.objects[k].seen == b.objects[k].seen));
    CHECK(a.objects[k].mean == b.objects[k].mean);
    CHECK(a.objects[k].argmax == b.objects[k].argmax);
    CHECK(a.objects[k].argmin == b.objects[k].argmin);
  }
}
}  // namespace

TEST_CASE("memory map without memory equals MapBuilder's map exactly", "[memory_map]") {
  const Scene s = two_objects();
  for (int splat : {0, 1, 2, 10, 11}) {  // 10 + r: the max rule with splat r
    MapBuilder plain;
    plain.settings.splat_radius = splat % 10;
    plain.settings.pixel = splat >= 10 ? PixelRule::max : PixelRule::mean;
    MemoryMapBuilder mem;
    mem.settings.map = plain.settings;
    check_same(mem.uncertainty(s.estimates, s.heights), plain.uncertainty(s.estimates, s.heights));
    // Empty remembered surfaces (objects seen for the first time) change nothing either.
    check_same(mem.uncertainty(s.estimates, s.heights, {RememberedSurface{}, RememberedSurface{}}),
               plain.uncertainty(s.estimates, s.heights));
  }
}

TEST_CASE("memory map: a region seen in an earlier view is not raised, more views lower it", "[memory_map]") {
  const Scene s = two_objects();
  MemoryMapBuilder mem;
  mem.settings.map.splat_radius = 0;
  mem.settings.view_decay = 0.25f;
  const UncertaintyMap plain = MapBuilder{mem.settings.map}.uncertainty(s.estimates, s.heights);
  // Object 2 (hidden now): its left half was seen in one earlier view, nothing else.
  const UncertaintyMap m =
      mem.uncertainty(s.estimates, s.heights, {RememberedSurface{}, remembered_columns(s.estimates[1], 0, 5, 1)});
  const ObjectFootprint& fp = m.objects[1];
  REQUIRE(fp.pixels.size() == 100);
  for (std::size_t j = 0; j < 100; ++j) {
    const int col = static_cast<int>(j % 10);  // pixels ascend row by row, as the square's points
    const float s_value = 0.3f + 0.02f * static_cast<float>(col);
    if (col < 5) {
      CHECK(fp.seen[j] == 1);
      CHECK(fp.uncertainty[j] == Approx(s_value));  // seen once: the estimator's value
    } else {
      CHECK(fp.seen[j] == 0);
      CHECK(fp.uncertainty[j] == Approx(1.0f - (1.0f - s_value) * 0.5f));  // MapBuilder's raise
      CHECK(fp.uncertainty[j] == plain.objects[1].uncertainty[j]);
    }
  }
  CHECK(fp.mean < plain.objects[1].mean);
  // Object 1 is unchanged (nothing remembered).
  CHECK((m.objects[0].uncertainty == plain.objects[0].uncertainty));

  // Three views of the left half: u = s * 0.75^2; beyond max_views no further drop.
  const UncertaintyMap three =
      mem.uncertainty(s.estimates, s.heights, {RememberedSurface{}, remembered_columns(s.estimates[1], 0, 5, 3)});
  CHECK(three.objects[1].uncertainty[0] == Approx(0.3f * 0.5625f));
  mem.settings.max_views = 2;
  const UncertaintyMap capped =
      mem.uncertainty(s.estimates, s.heights, {RememberedSurface{}, remembered_columns(s.estimates[1], 0, 5, 3)});
  CHECK(capped.objects[1].uncertainty[0] == Approx(0.3f * 0.75f));
  // The global map keeps the per-pixel maximum and its owner.
  const int idx = three.objects[1].pixels[0];
  CHECK(three.uncertainty.data[static_cast<std::size_t>(idx)] == Approx(0.3f * 0.5625f));
  CHECK(three.owner.data[static_cast<std::size_t>(idx)] == 2);
}

TEST_CASE("memory map: remembered points splat like the completed ones - the same on any thread count",
          "[memory_map]") {
  const Scene s = two_objects();
  MemoryMapBuilder mem;
  mem.settings.map.splat_radius = 1;
  const std::vector<RememberedSurface> remembered{remembered_columns(s.estimates[0], 8, 10, 2),
                                                  remembered_columns(s.estimates[1], 0, 5, 1)};
  const UncertaintyMap m = mem.uncertainty(s.estimates, s.heights, remembered);
  // Object 2 (hidden now, columns 130-139): remembered columns 0-4 splat one pixel further, so
  // its footprint (129-140, one pixel of splat around the square) is seen up to column 5.
  const ObjectFootprint& fp = m.objects[1];
  REQUIRE(fp.pixels.size() == 144);
  for (std::size_t j = 0; j < fp.pixels.size(); ++j) {
    const int col = fp.pixels[j] % m.grid.width - 130;
    INFO("column " << col);
    CHECK(fp.seen[j] == (col <= 5 ? 1 : 0));
  }
  for (int threads : {2, 3, 0}) check_same(mem.uncertainty(s.estimates, s.heights, remembered, threads), m);
}

TEST_CASE("memory map rejects bad input", "[memory_map]") {
  const Scene s = two_objects();
  MemoryMapBuilder mem;
  CHECK_THROWS_AS(mem.uncertainty(s.estimates, s.heights, {RememberedSurface{}}), Error);
  RememberedSurface bad = remembered_columns(s.estimates[1], 0, 5, 1);
  bad.views.pop_back();
  CHECK_THROWS_AS(mem.uncertainty(s.estimates, s.heights, {RememberedSurface{}, bad}), Error);
  mem.settings.view_decay = 1.0f;
  CHECK_THROWS_AS(mem.uncertainty(s.estimates, s.heights), Error);
  mem.settings.view_decay = 0.25f;
  mem.settings.max_views = 0;
  CHECK_THROWS_AS(mem.uncertainty(s.estimates, s.heights), Error);
}
