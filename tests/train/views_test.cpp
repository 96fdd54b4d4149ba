#include "clutterest/nn/layers.hpp"

#include <catch2/catch.hpp>

#include "clutterest/geometry/mesh_distance.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest/objects/primitives.hpp"
#include "clutterest/train/views.hpp"

using namespace clutterest;

TEST_CASE("views are deterministic per seed") {
  const auto objects = ycb_catalogue();
  const ViewSettings s;
  const View a = sample_view(objects, s, 123), b = sample_view(objects, s, 123), c = sample_view(objects, s, 124);
  CHECK(a.object == b.object);
  CHECK(a.deformation == b.deformation);
  CHECK(a.partial == b.partial);
  CHECK(a.depth.data == b.depth.data);
  CHECK(a.neighbors.size() == b.neighbors.size());
  CHECK((a.partial.cols() != c.partial.cols() || a.partial != c.partial));
}

TEST_CASE("a view sees the target's true surface from above, resting on the table") {
  const auto objects = ycb_catalogue();
  ViewSettings s;
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    const View v = sample_view(objects, s, seed);
    INFO("seed " << seed << " object " << v.name);
    REQUIRE(v.partial.cols() >= s.min_points);
    CHECK(v.mesh.vertices.row(2).minCoeff() == Approx(0.0f).margin(1e-5));
    CHECK(v.visible_fraction >= s.min_visible_fraction);
    for (int k = 0; k < 3; ++k) {
      CHECK(v.deformation[k] >= s.deformation_min);
      CHECK(v.deformation[k] <= s.deformation_max);
    }
    // Every visible point lies on the true surface up to the depth noise (5 sigma) and the
    // rasteriser's sub-pixel error.
    const MeshDistanceGrid grid(v.mesh, 0.02f);
    int far = 0;
    for (Eigen::Index i = 0; i < v.partial.cols(); ++i) far += grid.distance(v.partial.col(i)) > 0.006f;
    CHECK(far <= v.partial.cols() / 100);
    // Neighbours rest on the table or on other objects, never below the table.
    for (const auto& n : v.neighbors) CHECK(n.vertices.row(2).minCoeff() >= -1e-4f);
  }
}

TEST_CASE("a box comes to rest on one of its faces") {
  const auto objects = ycb_catalogue();
  const int box = static_cast<int>(&find_object(objects, "cracker_box") - objects.data());
  ViewSettings s;
  s.max_neighbors = 0;
  for (std::uint64_t seed = 10; seed < 16; ++seed) {
    const View v = sample_view(objects, s, seed, box);
    const float top = v.mesh.vertices.row(2).maxCoeff();
    for (Eigen::Index i = 0; i < v.mesh.num_vertices(); ++i) {
      const float z = v.mesh.vertices(2, i);
      REQUIRE((std::abs(z) < 1e-4f || std::abs(z - top) < 1e-4f));
    }
    CHECK(v.neighbors.empty());
    CHECK(v.visible_fraction == 1.0f);
  }
}

TEST_CASE("the height-field drop rests an object exactly on what lies below it") {
  const TriangleMesh below = make_box(Vec3(0.10f, 0.10f, 0.05f));  // centred at the origin
  TriangleMesh a = below;
  a.vertices.row(2).array() += 0.025f;  // on the table: z in [0, 0.05]
  detail::HeightField field(Vec2::Zero(), 0.3f, 0.004f);
  field.add(a);
  TriangleMesh b = make_box(Vec3(0.06f, 0.06f, 0.04f));
  b.vertices.row(2).array() += 0.02f;  // bottom at z = 0
  b.vertices.row(0).array() += 0.03f;  // overlaps a's footprint
  CHECK(field.drop_height(b) == Approx(0.05f).margin(1e-6));
  b.vertices.row(0).array() += 0.2f;  // beside it: stays on the table
  CHECK(field.drop_height(b) == Approx(0.0f).margin(1e-6));
}

TEST_CASE("sample_view rejects bad settings") {
  const auto objects = ycb_catalogue();
  ViewSettings s;
  s.max_neighbors = -1;
  CHECK_THROWS_AS(sample_view(objects, s, 1), Error);
  CHECK_THROWS_AS(sample_view({}, ViewSettings{}, 1), Error);
  CHECK_THROWS_AS(sample_view(objects, ViewSettings{}, 1, 999), Error);
}

TEST_CASE("heap views: a target placed after 'under' neighbours lies on them, and is occluded") {
  const auto objects = ycb_catalogue();
  ViewSettings s;
  s.heap_probability = 1.0f;
  s.under_probability = 1.0f;  // every neighbour first: the target is dropped onto the heap
  s.heap_min_neighbors = s.heap_max_neighbors = 6;
  s.heap_near = 0.1f;
  s.heap_far = 0.3f;  // neighbours overlap the target's footprint
  int raised = 0;
  for (std::uint64_t seed = 20; seed < 26; ++seed) {
    const View v = sample_view(objects, s, seed);
    INFO("seed " << seed);
    CHECK(v.neighbors.size() == 6u);
    CHECK(v.visible_fraction >= s.heap_min_visible);
    raised += v.mesh.vertices.row(2).minCoeff() > 0.005f;
    // Nothing penetrates the table, and the target's pose still maps its frame to its mesh.
    for (const auto& n : v.neighbors) CHECK(n.vertices.row(2).minCoeff() >= -1e-4f);
    const TriangleMesh m = transformed(scaled(objects[static_cast<std::size_t>(v.object)].mesh, v.deformation), v.pose);
    CHECK((m.vertices - v.mesh.vertices).cwiseAbs().maxCoeff() < 1e-4f);
  }
  CHECK(raised >= 5);  // with neighbours under its footprint the target rests above the table
  // Under nothing (under_probability 0): the target stays on the table.
  s.under_probability = 0.0f;
  for (std::uint64_t seed = 20; seed < 23; ++seed)
    CHECK(sample_view(objects, s, seed).mesh.vertices.row(2).minCoeff() == Approx(0.0f).margin(1e-5));
}

TEST_CASE("view variety: upright poses, exact depth, camera height and focal length") {
  const auto objects = ycb_catalogue();
  ViewSettings s;
  s.max_neighbors = 0;
  s.upright_probability = 1.0f;
  s.noise_free_probability = 1.0f;
  s.camera_height_min = 0.6f;
  s.camera_height_max = 0.8f;
  s.focal_scale_min = 1.2f;
  s.focal_scale_max = 1.3f;
  for (std::uint64_t seed = 30; seed < 36; ++seed) {
    const View v = sample_view(objects, s, seed);
    INFO("seed " << seed << " " << v.name);
    // Upright: the pose's rotation is a yaw about world z.
    CHECK(v.pose.linear()(2, 2) == Approx(1.0f).margin(1e-6));
    // The camera looks straight down from the drawn height, with scaled focal lengths.
    const Vec3 eye = v.camera.camera_to_world.translation();
    CHECK(eye.z() >= 0.6f);
    CHECK(eye.z() <= 0.8f);
    CHECK(v.camera.intrinsics.fx >= 1.2f * 600.0f - 1e-3f);
    CHECK(v.camera.intrinsics.fx <= 1.3f * 600.0f + 1e-3f);
    CHECK(v.camera.intrinsics.fy == v.camera.intrinsics.fx);
    // Exact depth: every visible point is on the true surface to within the rasteriser's error.
    const MeshDistanceGrid grid(v.mesh, 0.02f);
    double worst = 0.0;
    for (Eigen::Index i = 0; i < v.partial.cols(); ++i)
      worst = std::max(worst, double(grid.distance(v.partial.col(i))));
    CHECK(worst < 1e-3);
  }
}

TEST_CASE("view profiles: named ones, and the shifted sensor lies outside the varied one") {
  const ViewSettings p = ViewSettings::named("paper"), v = ViewSettings::named("varied"),
                     sh = ViewSettings::named("shifted");
  CHECK(p.heap_probability == 0.0f);
  CHECK(p.camera_height_max == 0.0f);
  CHECK(v.heap_probability > 0.0f);
  CHECK(sh.camera_height_min > v.camera_height_max);
  CHECK(sh.focal_scale_max < v.focal_scale_min);
  CHECK(sh.depth_noise > v.depth_noise_max);
  CHECK(ViewSettings::named("tilted").tilt_probability > 0.0f);
  CHECK(v.tilt_probability == 0.0f);  // the shipped models' views are never tilted
  CHECK_THROWS_WITH(ViewSettings::named("bogus"), Catch::Contains("bogus"));
  // Deterministic per seed in every profile.
  const auto objects = ycb_catalogue();
  const View a = sample_view(objects, v, 77), b = sample_view(objects, v, 77);
  CHECK(a.partial == b.partial);
  CHECK(a.camera.camera_to_world.matrix() == b.camera.camera_to_world.matrix());
  ViewSettings bad = v;
  bad.heap_far = 0.01f;  // < heap_near
  CHECK_THROWS_AS(sample_view(objects, bad, 1), Error);
  bad = v;
  bad.camera_height_min = 0.0f;
  CHECK_THROWS_AS(sample_view(objects, bad, 1), Error);
}

TEST_CASE("tilted views: a target on others is turned about a horizontal axis, its pose still exact") {
  const auto objects = ycb_catalogue();
  ViewSettings flat;
  flat.heap_probability = 1.0f;
  flat.under_probability = 1.0f;
  flat.heap_min_neighbors = flat.heap_max_neighbors = 6;
  flat.heap_near = 0.1f;
  flat.heap_far = 0.3f;
  ViewSettings tilted = flat;
  tilted.tilt_probability = 1.0f;
  tilted.tilt_max = 0.8f;
  int compared = 0;
  for (std::uint64_t seed = 40; seed < 52; ++seed) {
    const View a = sample_view(objects, flat, seed), b = sample_view(objects, tilted, seed);
    INFO("seed " << seed << " " << b.name);
    const TriangleMesh m = transformed(scaled(objects[static_cast<std::size_t>(b.object)].mesh, b.deformation), b.pose);
    CHECK((m.vertices - b.mesh.vertices).cwiseAbs().maxCoeff() < 1e-4f);
    for (const auto& n : b.neighbors) CHECK(n.vertices.row(2).minCoeff() >= -1e-4f);
    if (a.object != b.object || a.deformation != b.deformation) continue;  // a rejected draw went another way
    // Same target drawn: the tilted rotation is the resting one turned by at most tilt_max about
    // a horizontal axis.
    ++compared;
    const Eigen::AngleAxisf turn(Mat3(b.pose.linear() * a.pose.linear().transpose()));
    CHECK(turn.angle() <= tilted.tilt_max + 1e-4f);
    if (turn.angle() > 0.05f) CHECK(std::abs(turn.axis().z()) < 1e-3f);
  }
  CHECK(compared >= 6);
  // A box turned by hand: footprint centre and lowest point kept, the pose follows the mesh.
  detail::RestingObject r;
  r.mesh = make_box(Vec3(0.1f, 0.06f, 0.04f));
  r.mesh.vertices.colwise() += Vec3(0.2f, -0.1f, 0.02f);
  r.pose = Pose::Identity();
  r.pose.translation() = Vec3(0.2f, -0.1f, 0.02f);
  const TriangleMesh original = make_box(Vec3(0.1f, 0.06f, 0.04f));
  detail::tilt(r, 0.5f, 0.0f);  // about world x
  const Vec3 lo = r.mesh.vertices.rowwise().minCoeff(), hi = r.mesh.vertices.rowwise().maxCoeff();
  CHECK(0.5f * (lo.x() + hi.x()) == Approx(0.2f).margin(1e-5));
  CHECK(0.5f * (lo.y() + hi.y()) == Approx(-0.1f).margin(1e-5));
  CHECK(lo.z() == Approx(0.0f).margin(1e-5));  // the box's lowest point was at 0.02 - 0.02
  // Turned about x by 0.5 rad: the y-z extent of a 0.06 x 0.04 rectangle.
  CHECK(hi.y() - lo.y() == Approx(0.06 * std::cos(0.5) + 0.04 * std::sin(0.5)).epsilon(1e-4));
  CHECK(hi.z() - lo.z() == Approx(0.06 * std::sin(0.5) + 0.04 * std::cos(0.5)).epsilon(1e-4));
  CHECK(hi.x() - lo.x() == Approx(0.1f).epsilon(1e-5));
  CHECK((transformed(original, r.pose).vertices - r.mesh.vertices).cwiseAbs().maxCoeff() < 1e-5f);
  ViewSettings bad = tilted;
  bad.tilt_probability = 1.5f;
  CHECK_THROWS_WITH(sample_view(objects, bad, 1), Catch::Contains("tilt_probability"));
}
