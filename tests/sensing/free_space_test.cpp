#include <catch2/catch.hpp>

#include "clutterest/core/error.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/geometry/sampling.hpp"
#include "clutterest/objects/primitives.hpp"
#include "clutterest/sensing/free_space.hpp"
#include "clutterest/sensing/rasterizer.hpp"

using namespace clutterest;

namespace {
// The default top-down camera 1 m above an empty table: every pixel sees depth 1.
DepthImage flat_table(const Camera& cam) { return DepthImage(cam.intrinsics.width, cam.intrinsics.height, 1.0f); }
Space label_of(const Vec3& p, const DepthImage& d, const Camera& cam, FreeSpaceSettings s = {}) {
  Cloud c(3, 1);
  c.col(0) = p;
  return classify_space(c, d, cam, s).front();
}
// The flat table with a 0.2 m high block seen on pixels [300, 340)^2 (depth 0.8) and a hole
// without returns on [100, 110)^2.
DepthImage block_and_hole(const Camera& cam) {
  DepthImage d = flat_table(cam);
  for (int v = 300; v < 340; ++v)
    for (int u = 300; u < 340; ++u) d(u, v) = 0.8f;
  for (int v = 100; v < 110; ++v)
    for (int u = 100; u < 110; ++u) d(u, v) = 0.0f;
  return d;
}
// The world point on pixel (u, v)'s ray at height z.
Vec3 on_ray(const Camera& cam, int u, int v, float z) {
  return Vec3(cam.camera_to_world * cam.unproject(static_cast<float>(u), static_cast<float>(v), 1.0f - z));
}
}  // namespace

TEST_CASE("free space: exact labels over an empty table", "[free_space]") {
  const Camera cam = Camera::top_down();
  const DepthImage d = flat_table(cam);
  CHECK(label_of(Vec3(0.1f, 0.05f, 0.2f), d, cam) == Space::free);       // 0.8 m from the camera, table at 1.0
  CHECK(label_of(Vec3(0.1f, 0.05f, 0.002f), d, cam) == Space::surface);  // within the 4 mm margin
  CHECK(label_of(Vec3(0.1f, 0.05f, -0.1f), d, cam) == Space::hidden);    // under the table
  CHECK(label_of(Vec3(0.0f, 0.0f, 1.5f), d, cam) == Space::unknown);     // behind the camera
  CHECK(label_of(Vec3(3.0f, 0.0f, 0.1f), d, cam) == Space::unknown);     // outside the image
  FreeSpaceSettings wide;
  wide.margin = 0.25f;
  CHECK(label_of(Vec3(0.1f, 0.05f, 0.2f), d, cam, wide) == Space::surface);
}

TEST_CASE("free space: depth edges and missing returns are not evidence of free space", "[free_space]") {
  const Camera cam = Camera::top_down();
  const DepthImage d = block_and_hole(cam);
  auto at = [&](int u, int v, float z) { return on_ray(cam, u, v, z); };
  CHECK(label_of(at(320, 320, 0.1f), d, cam) == Space::hidden);  // under the block's top
  CHECK(label_of(at(320, 320, 0.25f), d, cam) == Space::free);   // above it
  CHECK(label_of(at(320, 320, 0.2f), d, cam) == Space::surface);
  // Just outside the block: its own pixel sees the table, its neighbour the block's top.
  CHECK(label_of(at(299, 320, 0.1f), d, cam) == Space::unknown);
  FreeSpaceSettings own_pixel;
  own_pixel.window = 0;
  CHECK(label_of(at(299, 320, 0.1f), d, cam, own_pixel) == Space::free);
  CHECK(label_of(at(297, 320, 0.1f), d, cam) == Space::free);     // two pixels away: clear
  CHECK(label_of(at(105, 105, 0.1f), d, cam) == Space::unknown);  // no return
  CHECK(label_of(at(110, 105, 0.1f), d, cam) == Space::free);     // beside the hole (no evidence there, no veto)
}

TEST_CASE("free space: a rendered object's surface is never free, the air above it is", "[free_space]") {
  const Camera cam = Camera::top_down();
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisf(0.4f, Vec3::UnitZ()).toRotationMatrix();
  pose.translation() = Vec3(0.05f, -0.03f, 0.04f);
  const TriangleMesh box = transformed(make_box(Vec3(0.08f, 0.05f, 0.08f)), pose);
  const RenderedFrame f = render(cam, {box});
  // Every point of the true surface (seen or not) is surface or hidden, never free.
  const Cloud surface = sample_surface(box, 4000, 7);
  const std::vector<Space> s = classify_space(surface, f.depth, cam);
  std::size_t seen = 0, hidden = 0;
  for (Space x : s) {
    CHECK(x != Space::free);
    seen += x == Space::surface;
    hidden += x == Space::hidden;
  }
  CHECK(seen > 500);     // the top and what the camera sees of the walls
  CHECK(hidden > 1500);  // the bottom and the far walls
  // The air 2-10 cm above the box top, over its footprint: free (or unknown at the rim).
  Rng rng(11);
  Cloud air(3, 500);
  for (Eigen::Index i = 0; i < air.cols(); ++i)
    air.col(i) = pose * Vec3(static_cast<float>(rng.uniform(-0.035, 0.035)),
                             static_cast<float>(rng.uniform(-0.02, 0.02)), static_cast<float>(rng.uniform(0.06, 0.14)));
  std::size_t free = 0;
  for (Space x : classify_space(air, f.depth, cam)) {
    CHECK((x == Space::free || x == Space::unknown));
    free += x == Space::free;
  }
  CHECK(free > 450);
  // outside_free_space keeps exactly the non-free columns, in order.
  Cloud both(3, 2);
  both.col(0) = air.col(0);
  both.col(1) = surface.col(0);
  const std::vector<Eigen::Index> keep = outside_free_space(both, f.depth, cam);
  REQUIRE(keep.size() == 1);
  CHECK(keep.front() == 1);
}

TEST_CASE("free space: bad inputs are refused", "[free_space]") {
  const Camera cam = Camera::top_down();
  const DepthImage d = flat_table(cam);
  Cloud p = Cloud::Zero(3, 2);
  FreeSpaceSettings s;
  s.margin = -1.0f;
  CHECK_THROWS_AS(classify_space(p, d, cam, s), Error);
  CHECK_THROWS_AS(classify_space(p, DepthImage(10, 10, 1.0f), cam), Error);
  p(0, 1) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(classify_space(p, d, cam), Error);
  CHECK(classify_space(Cloud(3, 0), d, cam).empty());
}

TEST_CASE("free space: the strict window (the memory's) never calls an edge, a hole or the border free",
          "[free_space]") {
  const Camera cam = Camera::top_down();
  const DepthImage d = block_and_hole(cam);
  auto at = [&](int u, int v, float z) { return on_ray(cam, u, v, z); };
  FreeSpaceSettings strict;
  strict.rule = WindowRule::strict;
  // A depth edge: unknown for the free-space rule, surface (no claim) for the strict rule.
  CHECK(label_of(at(299, 320, 0.1f), d, cam) == Space::unknown);
  CHECK(label_of(at(299, 320, 0.1f), d, cam, strict) == Space::surface);
  // Beside a hole: the free-space rule skips the missing returns, the strict rule does not.
  CHECK(label_of(at(110, 105, 0.1f), d, cam) == Space::free);
  CHECK(label_of(at(110, 105, 0.1f), d, cam, strict) == Space::surface);
  // On the image's border: the window leaves the image.
  CHECK(label_of(at(0, 240, 0.1f), d, cam) == Space::free);
  CHECK(label_of(at(0, 240, 0.1f), d, cam, strict) == Space::unknown);
  // Away from all of them both rules agree.
  for (const Vec3& p : {at(320, 320, 0.25f), at(320, 320, 0.1f), at(320, 320, 0.2f), at(200, 200, 0.1f)})
    CHECK(label_of(p, d, cam, strict) == label_of(p, d, cam));
}
