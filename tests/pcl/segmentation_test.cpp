// PclDepthSegmenter on scenes rendered with the core rasteriser: separate objects come out as
// exactly their instances, touching boxes of different heights are separated, the table need not
// be at z = 0 or square to the camera, and hostile frames give an empty mask, not an exception.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "clutterest/eval/segmentation.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/objects/primitives.hpp"
#include "clutterest/pcl/segmentation.hpp"
#include "clutterest/sensing/rasterizer.hpp"
#include "clutterest/sensing/sensor_model.hpp"

using namespace clutterest;

namespace segmentation_test {

Camera camera(float height = 1.0f) {
  Camera c = Camera::top_down(height);
  c.intrinsics = {480, 480, 450.0f, 450.0f, 239.5f, 239.5f};
  return c;
}

Pose at(float x, float y, float z, float yaw = 0.0f, float roll = 0.0f) {
  Pose p = Pose::Identity();
  p.linear() = (Eigen::AngleAxisf(yaw, Vec3::UnitZ()) * Eigen::AngleAxisf(roll, Vec3::UnitX())).toRotationMatrix();
  p.translation() = Vec3(x, y, z);
  return p;
}

Observation observe(const Camera& cam, const std::vector<TriangleMesh>& meshes) {
  const RenderedFrame f = render(cam, meshes);
  return Observation{f.depth, f.mask, f.color, cam};
}

/// Every true object is matched one-to-one with IoU >= `bound` and no prediction is left over.
void require_exact_instances(const InstanceMask& pred, const InstanceMask& truth, double bound) {
  const MaskOverlap m = mask_overlap(pred, truth);
  REQUIRE(m.num_pred == m.num_truth);
  const std::vector<MaskMatch> matches = match_masks(m, 0.0);
  REQUIRE(matches.size() == static_cast<std::size_t>(m.num_truth));
  for (const MaskMatch& c : matches) {
    INFO("true id " << c.truth << " predicted " << c.pred << " IoU " << c.iou);
    CHECK(c.iou >= bound);
  }
}

std::vector<TriangleMesh> separate_objects() {
  return {transformed(make_box(Vec3(0.12f, 0.08f, 0.05f)), at(-0.2f, -0.12f, 0.025f)),
          transformed(make_box(Vec3(0.09f, 0.07f, 0.03f)), at(0.17f, 0.15f, 0.015f, 0.6f)),
          transformed(make_cylinder(0.04f, 0.10f), at(0.12f, -0.2f, 0.05f)),
          transformed(make_cylinder(0.033f, 0.12f), at(-0.15f, 0.2f, 0.033f, 0.3f, 1.5708f))};
}

}  // namespace segmentation_test

TEST_CASE("separate boxes and cylinders on a table come out as exactly their instances", "[pcl][segmentation]") {
  using namespace segmentation_test;
  const Observation obs = observe(camera(), separate_objects());
  const PclDepthSegmenter seg;
  const DepthSegmentation r = seg.segment(obs);
  REQUIRE(r.table_found);
  // The table is z = 0 seen from 1 m: normal along the camera axis, 1 m away.
  CHECK(std::abs(r.plane[2]) == Approx(1.0f).margin(1e-3));
  CHECK(r.plane[3] == Approx(1.0f).margin(2e-3));
  CHECK(r.objects == 4);
  require_exact_instances(r.mask, obs.mask, 0.9);
  // Deterministic: the same frame gives the same mask.
  CHECK(seg(obs).data == r.mask.data);
}

TEST_CASE("the table need not be at z = 0 nor square to the camera", "[pcl][segmentation]") {
  using namespace segmentation_test;
  Camera cam = camera(0.8f);
  cam.camera_to_world.linear() =
      cam.camera_to_world.linear() * Eigen::AngleAxisf(0.15f, Vec3::UnitX()).toRotationMatrix();
  const Observation obs = observe(cam, separate_objects());
  const DepthSegmentation r = PclDepthSegmenter{}.segment(obs);
  REQUIRE(r.table_found);
  CHECK(std::acos(std::abs(r.plane[2])) == Approx(0.15f).margin(5e-3));
  require_exact_instances(r.mask, obs.mask, 0.9);
}

TEST_CASE("two touching boxes of different heights are separated", "[pcl][segmentation]") {
  using namespace segmentation_test;
  const std::vector<TriangleMesh> boxes = {transformed(make_box(Vec3(0.1f, 0.1f, 0.04f)), at(-0.05f, 0.0f, 0.02f)),
                                           transformed(make_box(Vec3(0.1f, 0.1f, 0.07f)), at(0.05f, 0.0f, 0.035f))};
  const Observation obs = observe(camera(), boxes);
  const DepthSegmentation r = PclDepthSegmenter{}.segment(obs);
  CHECK(r.objects == 2);
  require_exact_instances(r.mask, obs.mask, 0.9);
}

TEST_CASE("hostile frames: no depth, an empty table, one object filling the view", "[pcl][segmentation]") {
  using namespace segmentation_test;
  const Camera cam = camera();
  const PclDepthSegmenter seg;
  const auto all_zero = [](const InstanceMask& m) {
    for (const std::uint16_t id : m.data) {
      if (id != 0) return false;
    }
    return true;
  };
  Observation nan_frame{DepthImage(480, 480, std::numeric_limits<float>::quiet_NaN()), {}, {}, cam};
  DepthSegmentation r = seg.segment(nan_frame);
  CHECK_FALSE(r.table_found);
  CHECK(r.objects == 0);
  CHECK(all_zero(r.mask));
  CHECK(r.mask.width == 480);

  Observation zero_frame{DepthImage(480, 480, 0.0f), {}, {}, cam};
  r = seg.segment(zero_frame);
  CHECK(r.objects == 0);
  CHECK(all_zero(r.mask));

  r = seg.segment(observe(cam, {}));
  CHECK(r.table_found);
  CHECK(r.objects == 0);
  CHECK(all_zero(r.mask));

  // A box wider than the view: its top is the dominant plane, nothing lies above it.
  const Observation giant = observe(cam, {transformed(make_box(Vec3(2.0f, 2.0f, 0.2f)), at(0, 0, 0.1f))});
  r = seg.segment(giant);
  CHECK(r.table_found);
  CHECK(r.plane[3] == Approx(0.8f).margin(2e-3));
  CHECK(r.objects == 0);

  // Invalid input throws.
  Observation wrong{DepthImage(100, 80, 1.0f), {}, {}, cam};
  CHECK_THROWS_AS(seg(wrong), Error);
  DepthSegmentationSettings bad;
  bad.min_height = 0.5f * bad.plane_distance;
  CHECK_THROWS_AS(PclDepthSegmenter{bad}, Error);
  bad = {};
  bad.smoothness_angle = 0.0f;
  CHECK_THROWS_AS(PclDepthSegmenter{bad}, Error);
}

TEST_CASE("GivenMasks returns the observation's masks, relabel_by_size orders ids by size", "[pcl][segmentation]") {
  using namespace segmentation_test;
  const Observation obs = observe(camera(), separate_objects());
  CHECK(GivenMasks{}(obs).data == obs.mask.data);
  Observation bad = obs;
  bad.mask = InstanceMask(3, 3, 0);
  CHECK_THROWS_AS(GivenMasks{}(bad), Error);
  InstanceMask m(5, 1, 0);
  m.data = {7, 7, 2, 9, 9};
  CHECK(relabel_by_size(m) == 3);
  CHECK(m.data == std::vector<std::uint16_t>{1, 1, 3, 2, 2});
  m.data = {7, 7, 2, 9, 9};
  CHECK(relabel_by_size(m, 2) == 2);
  CHECK(m.data == std::vector<std::uint16_t>{1, 1, 0, 2, 2});
}

TEST_CASE("with the realistic sensor the objects still come out as their instances", "[pcl][segmentation][sensor]") {
  using namespace segmentation_test;
  // The D435-like camera (docs/sensor.md): 3.8 mm depth noise on the table, 2.7-3.3 mm on the
  // tops, 1.5 mm depth steps, stereo shadows, lost rims and steep walls (depth 0). The scene: the
  // four separate objects and two touching boxes of different heights. Without the depth
  // smoothing (median_window = bilateral_sigma_s = 0) the segmenter finds no object here.
  const Camera cam = camera();
  std::vector<TriangleMesh> meshes = separate_objects();
  meshes.push_back(transformed(make_box(Vec3(0.1f, 0.1f, 0.04f)), at(0.02f, 0.02f, 0.02f)));
  meshes.push_back(transformed(make_box(Vec3(0.1f, 0.1f, 0.07f)), at(0.12f, 0.02f, 0.035f)));
  const Observation exact = observe(cam, meshes);
  const PclDepthSegmenter seg;
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    INFO("noise seed " << seed);
    Observation obs = exact;
    obs.depth = apply_sensor(exact.depth, cam, SensorModel::realsense_d435(), seed);
    std::size_t lost = 0, moved = 0;
    for (std::size_t i = 0; i < exact.depth.data.size(); ++i) {
      const float d = obs.depth.data[i];
      lost += d == 0.0f ? 1 : 0;
      moved += d > 0.0f && std::abs(d - exact.depth.data[i]) > 0.002f ? 1 : 0;
    }
    // The sensor really is noisy: most pixels move by > 2 mm, thousands are lost.
    CHECK(moved > exact.depth.data.size() / 2);
    CHECK(lost > 1000);
    const DepthSegmentation r = seg.segment(obs);
    REQUIRE(r.table_found);
    CHECK(r.plane[3] == Approx(1.0f).margin(3e-3));  // measured 0.998 - 1.0003
    CHECK(r.objects == 6);
    // Measured IoU 0.81 - 0.98 (the same for the three seeds): the mask's rims follow the lost
    // pixels, which do not depend on the noise. The lowest is the upright cylinder, whose steep
    // wall the sensor drops; 0.75 leaves a margin.
    require_exact_instances(r.mask, exact.mask, 0.75);
  }
}
