// clutterest_app::PclSegmenter, the programs' compiled-once depth segmenter: the same mask as
// clutterest::PclDepthSegmenter at its default settings, on a rendered scene whose instances it
// finds; an empty frame gives an empty mask.

#include "clutterest_app/depth_segmenter.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <limits>

#include "clutterest/objects/primitives.hpp"
#include "clutterest/pcl/segmentation.hpp"
#include "clutterest/sensing/rasterizer.hpp"

using namespace clutterest;

TEST_CASE("PclSegmenter: the default PclDepthSegmenter's mask, compiled once", "[app][segmentation]") {
  Camera cam = Camera::top_down(1.0f);
  cam.intrinsics = {320, 320, 300.0f, 300.0f, 159.5f, 159.5f};
  Pose a = Pose::Identity(), b = Pose::Identity();
  a.translation() = Vec3(-0.15f, -0.1f, 0.025f);
  b.translation() = Vec3(0.12f, 0.14f, 0.05f);
  const RenderedFrame f =
      render(cam, {transformed(make_box(Vec3(0.12f, 0.08f, 0.05f)), a), transformed(make_cylinder(0.04f, 0.10f), b)});
  const Observation obs{f.depth, f.mask, f.color, cam};
  const InstanceMask m = clutterest_app::PclSegmenter{}(obs);
  CHECK(m.data == PclDepthSegmenter{}(obs).data);
  CHECK(*std::max_element(m.data.begin(), m.data.end()) == 2);  // both objects, nothing else

  Observation empty = obs;
  std::fill(empty.depth.data.begin(), empty.depth.data.end(), std::numeric_limits<float>::quiet_NaN());
  const InstanceMask e = clutterest_app::PclSegmenter{}(empty);
  CHECK(std::all_of(e.data.begin(), e.data.end(), [](std::uint16_t v) { return v == 0; }));
}
