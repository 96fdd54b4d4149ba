// Example 01 on the partial view of a known box: the completed points are much closer to the
// whole box than what the camera saw, the scale is the box's, and the PLY carries U_shape.

#include "clutterest/explore/scripted_world.hpp"
#include "clutterest/geometry/chamfer.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/geometry/sampling.hpp"
#include "clutterest/objects/primitives.hpp"
#include "clutterest/pcl/io.hpp"

#include "run_example.hpp"

using namespace clutterest;

namespace {
// What the top-down camera sees of the box: the pixels of its mask, unprojected.
Cloud seen(ScriptedWorld& world) {
  const Observation obs = world.observe();
  std::vector<Vec3> pts;
  for (int v = 0; v < obs.depth.height; ++v)
    for (int u = 0; u < obs.depth.width; ++u)
      if (obs.mask(u, v) == 1)
        pts.push_back(obs.camera.camera_to_world *
                      obs.camera.unproject(static_cast<float>(u), static_cast<float>(v), obs.depth(u, v)));
  Cloud c(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) c.col(static_cast<Eigen::Index>(i)) = pts[i];
  return c;
}
}  // namespace

TEST_CASE("01_complete_a_cloud completes the partial view of a box", "[examples]") {
  const Vec3 size(0.06f, 0.04f, 0.08f);
  const Vec2 centre(0.1f, 0.05f);
  const float yaw = 0.3f;
  ScriptedWorld world({ScriptedObject::box(centre, size, yaw)});
  const Cloud partial = seen(world);
  REQUIRE(partial.cols() > 1000);
  const std::string dir = example_test::scratch();
  write_ply(dir + "/box_partial.ply", partial, FileEncoding::ascii);

  const example_test::Output r =
      example_test::run("01_complete_a_cloud", "complete_a_cloud",
                        dir + "/box_partial.ply " CLUTTEREST_DEFAULT_MODEL " " + dir + "/box_completed.ply 1");
  INFO(r.out);
  REQUIRE(r.code == 0);
  const CloudWithScalars done = read_ply_with_scalars(dir + "/box_completed.ply", "uncertainty");
  REQUIRE(done.values.size() == done.points.cols());
  CHECK(done.values.minCoeff() >= 0.0f);
  CHECK(done.values.maxCoeff() <= 1.0f);
  const std::vector<double> points = example_test::numbers_of(r.out, "points:");
  CHECK(points.at(0) == partial.cols());
  CHECK(points.at(1) == done.points.cols());

  // The whole box surface, 20k points, and the Chamfer distance of each cloud to it.
  const TriangleMesh box =
      transformed(make_box(size), pose_from_xyz_yaw(Vec3(centre.x(), centre.y(), 0.5f * size.z()), yaw));
  const Cloud truth = sample_surface(box, 20000, 3);
  const double cd_seen = chamfer_distance(partial, truth).mean;
  const double cd_done = chamfer_distance(done.points, truth).mean;
  INFO("Chamfer to the box: observed " << cd_seen << " m, completed " << cd_done << " m");
  // Measured with the shipped model: observed 10.3 mm, completed 0.94-0.98 mm over seeds 1-9
  // (the truth sample's own spacing is about 1 mm). The bound leaves 50 % for other builds.
  CHECK(cd_done < 0.2 * cd_seen);
  CHECK(cd_done < 0.0015);

  // The extents in metres match the box (object frame axes: the box's, in some order; measured
  // errors 0.3-2.6 mm).
  std::vector<double> ext = example_test::numbers_of(r.out, "extents (m, object frame):");
  REQUIRE(ext.size() == 3);
  std::sort(ext.begin(), ext.end());
  CHECK(ext[0] == Approx(0.04).margin(0.005));
  CHECK(ext[1] == Approx(0.06).margin(0.005));
  CHECK(ext[2] == Approx(0.08).margin(0.005));
  const std::vector<double> u_scale = example_test::numbers_of(r.out, "scale uncertainty:");
  CHECK((u_scale.at(0) >= 0.0 && u_scale.at(0) <= 1.0));
  const std::vector<double> u_shape = example_test::numbers_of(r.out, "shape uncertainty:");
  REQUIRE(u_shape.size() == 6);  // min, median, mean, max, percent below 0.2, the 0.2
  CHECK(u_shape[0] == Approx(done.values.minCoeff()).margin(1e-4));
  CHECK(u_shape[3] == Approx(done.values.maxCoeff()).margin(1e-4));
}

TEST_CASE("01_complete_a_cloud: bad input is one line on stderr and exit 1", "[examples]") {
  const std::string dir = example_test::scratch();
  const example_test::Output r = example_test::run(
      "01_complete_a_cloud", "complete_a_cloud", dir + "/missing.ply " CLUTTEREST_DEFAULT_MODEL " " + dir + "/out.ply");
  CHECK(r.code == 1);
  CHECK(r.out.rfind("complete_a_cloud: ", 0) == 0);
  CHECK(r.out.find("missing.ply") != std::string::npos);
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  const example_test::Output seed =
      example_test::run("01_complete_a_cloud", "complete_a_cloud",
                        dir + "/missing.ply " CLUTTEREST_DEFAULT_MODEL " " + dir + "/out.ply 1x");
  CHECK(seed.code == 1);
  CHECK(seed.out.rfind("complete_a_cloud: SEED must be a non-negative integer, got '1x'", 0) == 0);
  CHECK(std::count(seed.out.begin(), seed.out.end(), '\n') == 1);
  CHECK(example_test::run("01_complete_a_cloud", "complete_a_cloud", "only_one_argument").code == 2);
}
