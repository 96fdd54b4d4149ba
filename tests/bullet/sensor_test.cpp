#include <catch2/catch.hpp>

#include "fixtures.hpp"

#include "clutterest/sensing/sensor_model.hpp"
#include "clutterest_bullet/bullet_world.hpp"

using namespace clutterest;
using namespace clutterest::bullet;

namespace {

// A 10 cm box at the table centre, no arm; the sensor as given.
BulletWorld box_world(const SensorModel& sensor, std::uint64_t noise_seed = 0) {
  BulletWorld::Settings s;
  s.with_arm = false;
  s.sensor = sensor;
  s.noise_seed = noise_seed;
  BulletWorld w(s);
  w.add_object(clutterest_test::box_model(Vec3(0.1f, 0.1f, 0.1f), 0.3f), Pose(Eigen::Translation3f(0.0f, 0.0f, 0.05f)));
  return w;
}

}  // namespace

TEST_CASE("BulletWorld sensor: exact by default, realistic = apply_sensor with the frame's seed", "[bullet][sensor]") {
  CHECK(BulletWorld::Settings{}.sensor.is_exact());
  BulletWorld exact = box_world(SensorModel::exact());
  const Observation truth = exact.observe();

  const SensorModel d435 = sensor_by_name("realistic");
  BulletWorld a = box_world(d435, 5), b = box_world(d435, 5), c = box_world(d435, 6);
  const Observation a0 = a.observe(), a1 = a.observe();
  CHECK(a0.depth.data == b.observe().depth.data);  // same settings, same frame
  CHECK(a0.depth.data != a1.depth.data);           // the next frame draws new noise
  CHECK(a0.depth.data != c.observe().depth.data);  // another noise seed
  // Frame k of a world that was never generated (scene seed 0).
  const std::uint64_t seed0 = derive_seed(derive_seed(derive_seed(5, 0), 0), 1);
  CHECK(a0.depth.data == apply_sensor(truth.depth, truth.camera, d435, seed0).data);
  CHECK(a0.mask.data == truth.mask.data);  // masks stay as rendered
}

TEST_CASE("sensor_by_name: exact | realistic, a clear error otherwise", "[bullet][sensor]") {
  CHECK(sensor_by_name("exact").is_exact());
  const SensorModel r = sensor_by_name("realistic");
  CHECK(r.disparity_sigma == SensorModel::realsense_d435().disparity_sigma);
  CHECK(r.occlusion_shadow);
  CHECK_THROWS_WITH(sensor_by_name("kinect"), Catch::Contains("unknown sensor 'kinect'"));
  BulletWorld::Settings s;
  s.sensor.disparity_sigma = -1.0;
  CHECK_THROWS_WITH(BulletWorld(s), Catch::Contains("disparity_sigma"));
}
