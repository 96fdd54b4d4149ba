#include "clutterest/eval/occlusion.hpp"

#include <catch2/catch.hpp>

#include <cmath>

#include "clutterest/objects/primitives.hpp"

using namespace clutterest;

namespace {

TriangleMesh box_at(const Vec3& size, const Vec3& centre) {
  Pose p = Pose::Identity();
  p.translation() = centre;
  return transformed(make_box(size), p);
}

}  // namespace

TEST_CASE("visible fraction: alone 1, fully covered 0, half covered about a half", "[occlusion]") {
  const Camera cam = Camera::top_down();
  // A low box, a board over it that hides it completely, and a box half under a second board.
  const std::vector<TriangleMesh> meshes = {
      box_at(Vec3(0.06f, 0.06f, 0.02f), Vec3(-0.2f, 0.0f, 0.01f)),   // 0: alone
      box_at(Vec3(0.06f, 0.06f, 0.02f), Vec3(0.0f, 0.0f, 0.01f)),    // 1: under board 2
      box_at(Vec3(0.12f, 0.12f, 0.01f), Vec3(0.0f, 0.0f, 0.05f)),    // 2: the board
      box_at(Vec3(0.06f, 0.06f, 0.02f), Vec3(0.2f, 0.0f, 0.01f)),    // 3: half under board 4
      box_at(Vec3(0.03f, 0.12f, 0.01f), Vec3(0.185f, 0.0f, 0.05f)),  // 4: covers x < 0.2
  };
  const RenderedFrame heap = render(cam, meshes);
  const std::vector<double> f = visible_fractions(cam, meshes, heap.mask);
  REQUIRE(f.size() == meshes.size());
  CHECK(f[0] == 1.0);
  CHECK(f[1] == 0.0);
  CHECK(f[2] == 1.0);
  CHECK(f[3] == Approx(0.5).margin(0.08));
  CHECK(f[4] == 1.0);

  // Brute force: the counts behind f[3].
  std::size_t in_heap = 0;
  for (const auto id : heap.mask.data) in_heap += id == 4;
  const RenderedFrame alone = render(cam, {meshes[3]});
  std::size_t full = 0;
  for (const auto id : alone.mask.data) full += id == 1;
  CHECK(f[3] == static_cast<double>(in_heap) / static_cast<double>(full));

  const OcclusionSummary s = summarize_visibility(f, 0.25);
  CHECK(s.objects == 5);
  CHECK(s.share_below == Approx(0.2));
  CHECK(s.mean == Approx((4.0 + f[3] - 1.0) / 5.0));
}

TEST_CASE("visible fraction: objects out of the scene, bad input", "[occlusion]") {
  const Camera cam = Camera::top_down();
  const std::vector<TriangleMesh> meshes = {box_at(Vec3(0.05f, 0.05f, 0.05f), Vec3(0, 0, 0.025f)), TriangleMesh{}};
  const RenderedFrame heap = render(cam, {meshes[0]});
  const std::vector<double> f = visible_fractions(cam, meshes, heap.mask);
  CHECK(f[0] == 1.0);
  CHECK(std::isnan(f[1]));
  CHECK(std::isnan(summarize_visibility({std::nan("")}).mean));
  CHECK_THROWS_AS(visible_fractions(cam, meshes, heap.mask, {1}), Error);
  CHECK_THROWS_AS(visible_fractions(cam, meshes, InstanceMask(3, 3, 0)), Error);
}
