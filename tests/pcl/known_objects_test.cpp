#include "clutterest/estimate/known_objects.hpp"

#include <catch2/catch.hpp>

#include "clutterest/estimate/passthrough.hpp"
#include "clutterest/explore/explorer.hpp"
#include "clutterest/geometry/chamfer.hpp"
#include "clutterest/objects/primitives.hpp"
#include "clutterest/pcl/registration.hpp"
#include "clutterest/sensing/rasterizer.hpp"

using namespace clutterest;

namespace {

using Known = KnownObjectsShapeEstimator<IcpRegistration, PassthroughShape>;

struct View {
  Observation obs;
  Cloud partial;  ///< object 1's pixels
  TriangleMesh truth;
};

/// `mesh` placed at `pose` (with `scale`), seen by the top-down camera with the table.
View look_at(const TriangleMesh& mesh, const Pose& pose, float scale = 1.0f) {
  View v;
  TriangleMesh m = mesh;
  m.vertices *= scale;
  v.truth = transformed(m, pose);
  v.obs.camera = Camera::top_down();
  RenderedFrame f = render(v.obs.camera, {v.truth});
  v.obs.depth = std::move(f.depth);
  v.obs.mask = std::move(f.mask);
  v.partial = depth_to_cloud(v.obs.depth, v.obs.camera, &v.obs.mask, 1);
  return v;
}

Pose resting(const Vec3& xy_z, float yaw) { return pose_from_xyz_yaw(xy_z, yaw); }

float chamfer_mm(const Cloud& a, const TriangleMesh& truth) {
  return static_cast<float>(chamfer_distance(a, sample_surface(truth, 6000, 5)).mean * 1000.0);
}

/// The Chamfer distance of a perfect completion with as many points: the sampling's floor.
float floor_mm(const TriangleMesh& truth, Eigen::Index points) {
  return chamfer_mm(sample_surface(truth, points, 77), truth);
}

/// The best fit of mesh `m` among `fits` (they come best first).
KnownFit best_of(const std::vector<KnownFit>& fits, int m) {
  for (const KnownFit& f : fits)
    if (f.model == m) return f;
  return {};
}

}  // namespace

TEST_CASE("scaled ICP recovers a known similarity, the rigid ICP reports scale 1", "[known][registration][pcl]") {
  const TriangleMesh box = make_box(Vec3(0.10f, 0.06f, 0.04f));
  const Cloud target = sample_surface(box, 3000, 1);
  const Pose truth = pose_from_xyz_yaw(Vec3(0.006f, -0.004f, 0.002f), 0.08f);
  const float s = 1.07f;  // target ~ truth * (s * source)
  const Cloud source = transform(truth.inverse(Eigen::Isometry), sample_surface(box, 2000, 2)) / s;
  const RegistrationResult r = ScaledIcpRegistration{}.align(source, target, Pose::Identity());
  REQUIRE(r.converged);
  CHECK(r.scale == Approx(s).epsilon(0.005));
  CHECK(pose_error(r.transform, truth, Vec3::Zero()).translation < 1e-3f);
  CHECK(IcpRegistration{}.align(source, target, Pose::Identity()).scale == 1.0f);
}

TEST_CASE("known objects: a box on the table is recognised, placed and completed", "[known][pcl]") {
  const std::vector<TriangleMesh> catalogue{make_cylinder(0.03f, 0.10f), make_box(Vec3(0.12f, 0.08f, 0.05f)),
                                            make_sphere(0.035f)};
  const Known known(catalogue, IcpRegistration{}, PassthroughShape{});
  const View v = look_at(catalogue[1], resting(Vec3(0.06f, -0.04f, 0.025f), 0.5f));
  REQUIRE(v.partial.cols() > 500);
  const KnownFit f = known.fit(v.partial, &v.obs);
  CHECK(f.model == 1);
  CHECK(f.accepted);
  CHECK(f.residual < 0.001f);
  CHECK(f.inliers > 0.95f);
  CHECK(f.free < 0.01f);
  CHECK(f.scale == Approx(1.0f).epsilon(0.02));
  // The completion is the whole box, its unseen bottom included.
  const ShapeEstimate e = known.estimate(v.partial, object_frame(v.partial), ScaleEstimate{}, 1, v.obs);
  CHECK_FALSE(e.fallback);
  REQUIRE(e.points.cols() == known.settings().output_points);
  CHECK(chamfer_mm(e.points, v.truth) < floor_mm(v.truth, e.points.cols()) + 0.3f);
  CHECK(e.points.row(2).minCoeff() < 0.002f);
  CHECK(e.uncertainty.maxCoeff() == e.uncertainty.minCoeff());
  CHECK(e.uncertainty[0] ==
        Approx(std::max(f.residual / known.settings().max_residual, f.free / known.settings().max_free)));
  // The explorer's step 3 hands the view to it.
  ObjectEstimate oe;
  oe.partial = v.partial;
  oe.frame = object_frame(v.partial);
  CHECK(estimate_shape(known, oe, 1, v.obs).points == e.points);
  STATIC_REQUIRE(ViewShapeEstimatorLike<Known>);
  STATIC_REQUIRE_FALSE(ViewShapeEstimatorLike<PassthroughShape>);
}

TEST_CASE("known objects: a cylinder on its side and a scaled box", "[known][pcl]") {
  const std::vector<TriangleMesh> catalogue{make_cylinder(0.033f, 0.101f), make_box(Vec3(0.11f, 0.089f, 0.035f))};
  const Known known(catalogue, IcpRegistration{}, PassthroughShape{});
  Pose side = resting(Vec3(-0.05f, 0.08f, 0.033f), 0.3f);
  side.linear() = side.linear() * Eigen::AngleAxisf(1.5707963f, Vec3::UnitX()).toRotationMatrix();
  const View lying = look_at(catalogue[0], side);
  const KnownFit c = known.fit(lying.partial, &lying.obs);
  CHECK(c.model == 0);
  CHECK(c.accepted);
  CHECK(chamfer_mm(known.surface(c), lying.truth) < floor_mm(lying.truth, known.settings().output_points) + 0.3f);

  // Off the camera's axis, so that two walls are seen as well as the top.
  const View big = look_at(catalogue[1], resting(Vec3(0.2f, 0.15f, 0.0184f), -0.2f), 1.05f);
  const KnownFit b = known.fit(big.partial, &big.obs);
  CHECK(b.model == 1);
  CHECK(b.accepted);
  // One view fixes the scale only loosely (a smaller box lies inside what was seen, nearly as
  // well): 1.025 was measured for 1.05, against 1.0 before the scale steps were re-centred.
  CHECK(b.scale > 1.015f);
  CHECK(b.scale < 1.065f);
  CHECK(chamfer_mm(known.surface(b), big.truth) < floor_mm(big.truth, known.settings().output_points) + 0.6f);
}

TEST_CASE("known objects: the free-space rule tells a box from a longer one with the same top", "[known][pcl]") {
  // Seen from above, the short box's top lies on the long box's top just as well: only the view,
  // which saw the table where the long box would continue, tells them apart.
  const std::vector<TriangleMesh> catalogue{make_box(Vec3(0.20f, 0.10f, 0.05f)), make_box(Vec3(0.10f, 0.10f, 0.05f))};
  const Known known(catalogue, IcpRegistration{}, PassthroughShape{});
  const View v = look_at(catalogue[1], resting(Vec3(0.0f, 0.0f, 0.025f), 0.0f));
  const std::vector<KnownFit> with = known.fits(v.partial, &v.obs);
  REQUIRE(!with.empty());
  CHECK(with[0].model == 1);
  CHECK(with[0].accepted);
  const KnownFit longer = best_of(with, 0);
  REQUIRE(longer.model == 0);
  CHECK(longer.free > 0.2f);
  CHECK_FALSE(longer.accepted);
  const std::vector<KnownFit> without = known.fits(v.partial, nullptr);
  for (int m : {0, 1}) {
    const KnownFit f = best_of(without, m);
    REQUIRE(f.model == m);
    CHECK(f.free == 0.0f);
    CHECK(f.residual < 0.001f);  // either box explains the seen top
    CHECK(f.accepted);
  }
}

TEST_CASE("known objects: a view no mesh explains goes to the fallback, which says so", "[known][pcl]") {
  const std::vector<TriangleMesh> catalogue{make_sphere(0.035f), make_cylinder(0.03f, 0.10f)};
  const Known known(catalogue, IcpRegistration{}, PassthroughShape{});
  const View v = look_at(make_box(Vec3(0.25f, 0.20f, 0.02f)), resting(Vec3(0.0f, 0.0f, 0.01f), 0.1f));
  const KnownFit f = known.fit(v.partial, &v.obs);
  CHECK_FALSE(f.accepted);
  const ObjectFrame frame = object_frame(v.partial);
  const ShapeEstimate e = known.estimate(v.partial, frame, ScaleEstimate{}, 3, v.obs);
  const ShapeEstimate direct = PassthroughShape{}.estimate(v.partial, frame, ScaleEstimate{}, 3);
  CHECK(e.fallback);
  CHECK(e.points == direct.points);
  CHECK(e.uncertainty == direct.uncertainty);
}

TEST_CASE("known objects: bad input is refused with a clear error", "[known][pcl]") {
  CHECK_THROWS_WITH(Known({}, IcpRegistration{}, PassthroughShape{}), Catch::Contains("catalogue is empty"));
  KnownObjectsSettings s;
  s.screen_samples = s.model_samples + 1;
  CHECK_THROWS_WITH(Known({make_sphere(0.03f)}, IcpRegistration{}, PassthroughShape{}, s),
                    Catch::Contains("screen_samples"));
  s = {};
  s.max_scale = 0.9f;
  CHECK_THROWS_AS(Known({make_sphere(0.03f)}, IcpRegistration{}, PassthroughShape{}, s), Error);
  TriangleMesh broken = make_sphere(0.03f);
  broken.faces(0, 0) = 1000000;
  CHECK_THROWS_AS(Known({broken}, IcpRegistration{}, PassthroughShape{}), Error);
  const Known known({make_sphere(0.03f)}, IcpRegistration{}, PassthroughShape{});
  CHECK_THROWS_WITH(known.fit(Cloud(3, 2), nullptr), Catch::Contains("partial cloud"));
  Cloud nan = Cloud::Zero(3, 10);
  nan(1, 4) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(known.fit(nan, nullptr), Error);
  KnownFit none;
  CHECK_THROWS_WITH(known.surface(none), Catch::Contains("unknown model"));
}
