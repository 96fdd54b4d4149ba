#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <string>

#include "clutterest/geometry/convex_hull.hpp"
#include "clutterest/geometry/mesh_topology.hpp"
#include "clutterest/objects/catalogue.hpp"

using namespace clutterest;

namespace {

struct Expected {
  const char* category;
  Vec3 size_mm;  // bounding box in the object frame (x, y, z)
  float mass;    // kg, published YCB
};

// Published YCB sizes (docs/objects.md) in our frames: boxes lie flat (x >= y >= z), bottles
// lie along x, cans, bowl and mug stand. The mug's x includes its handle (body 80 mm), the banana's
// y is the curvature of its arc (not published).
const std::map<std::string, Expected>& expected() {
  static const std::map<std::string, Expected> table{
      {"master_chef_can", {"cylinder", Vec3(102, 102, 139), 0.414f}},
      {"cracker_box", {"box", Vec3(210, 158, 60), 0.411f}},
      {"sugar_box", {"box", Vec3(175, 89, 38), 0.514f}},
      {"tomato_soup_can", {"cylinder", Vec3(66, 66, 101), 0.349f}},
      {"mustard_bottle", {"bottle", Vec3(175, 85, 50), 0.603f}},
      {"tuna_fish_can", {"cylinder", Vec3(85, 85, 33), 0.171f}},
      {"pudding_box", {"box", Vec3(110, 89, 35), 0.187f}},
      {"gelatin_box", {"box", Vec3(85, 73, 28), 0.097f}},
      {"potted_meat_can", {"box", Vec3(97, 82, 50), 0.370f}},
      {"banana", {"banana", Vec3(190, 55.8f, 36), 0.066f}},
      {"apple", {"fruit", Vec3(75, 75, 72), 0.068f}},
      {"orange", {"fruit", Vec3(73, 73, 73), 0.047f}},
      {"bleach_cleanser", {"bottle", Vec3(250, 98, 65), 1.131f}},
      {"bowl", {"bowl", Vec3(159, 159, 53), 0.147f}},
      {"mug", {"mug", Vec3(112.5f, 80, 82), 0.118f}},
      {"foam_brick", {"box", Vec3(75, 50, 50), 0.028f}},
  };
  return table;
}

// Winding number of a closed mesh about p (van Oosterom & Strackee solid angles): 1 inside, 0
// outside.
double winding_number(const TriangleMesh& m, const Vec3& p) {
  double total = 0.0;
  for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = (m.vertices.col(m.faces(0, f)) - p).cast<double>();
    const Eigen::Vector3d b = (m.vertices.col(m.faces(1, f)) - p).cast<double>();
    const Eigen::Vector3d c = (m.vertices.col(m.faces(2, f)) - p).cast<double>();
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2.0 * std::atan2(num, den);
  }
  return total / (4.0 * 3.14159265358979323846);
}

bool inside_convex(const TriangleMesh& part, const Vec3& p, double tol) {
  for (Eigen::Index f = 0; f < part.num_faces(); ++f) {
    const Eigen::Vector3d a = part.vertices.col(part.faces(0, f)).cast<double>();
    const Eigen::Vector3d b = part.vertices.col(part.faces(1, f)).cast<double>();
    const Eigen::Vector3d c = part.vertices.col(part.faces(2, f)).cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    if (n.dot(p.cast<double>() - a) > tol) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("ycb_catalogue: at least 14 objects, all listed in the published table") {
  const auto objects = ycb_catalogue();
  CHECK(objects.size() >= 14);
  CHECK(objects.size() == expected().size());
  for (const auto& o : objects) {
    INFO(o.name);
    CHECK(expected().count(o.name) == 1);
  }
}

TEST_CASE("ycb_catalogue: watertight, outward, centred, published sizes and masses") {
  for (const auto& o : ycb_catalogue()) {
    INFO(o.name);
    const Expected& e = expected().at(o.name);
    CHECK(o.category == e.category);
    const MeshTopology topo = mesh_topology(o.mesh);
    CHECK(topo.watertight());
    const double volume = signed_volume(o.mesh);
    CHECK(volume > 0.0);
    const Eigen::AlignedBox3f bb = bounds(o.mesh);
    CHECK(bb.center().norm() < 1e-6f);  // origin at the bounding-box centre
    const Vec3 size_mm = 1000.0f * bb.sizes();
    CHECK((size_mm - e.size_mm).cwiseAbs().maxCoeff() < 1.0f);  // within 1 mm
    CHECK(o.mass == Approx(e.mass));
    const double density = o.mass / volume;  // kg/m^3, plausible for packaged goods
    CHECK(density > 50.0);
    CHECK(density < 2000.0);
    CHECK(o.mesh.num_faces() >= 12);
    CHECK(o.mesh.num_faces() <= 2500);
  }
}

TEST_CASE("ycb_catalogue: convex parts are closed convex meshes that cover the mesh") {
  for (const auto& o : ycb_catalogue()) {
    INFO(o.name);
    REQUIRE_FALSE(o.convex_parts.empty());
    double parts_volume = 0.0;
    for (const auto& part : o.convex_parts) {
      REQUIRE(is_watertight(part));
      const double v = signed_volume(part);
      REQUIRE(v > 0.0);
      // Convex: equal to its own hull.
      CHECK(signed_volume(convex_hull(part)) == Approx(v).epsilon(1e-5));
      parts_volume += v;
    }
    // Every mesh vertex lies in some part (to 10 micrometres).
    for (Eigen::Index i = 0; i < o.mesh.num_vertices(); ++i) {
      bool covered = false;
      for (const auto& part : o.convex_parts) covered = covered || inside_convex(part, o.mesh.vertices.col(i), 1e-5);
      if (!covered) FAIL_CHECK("vertex " << i << " not in any convex part");
    }
    const double volume = signed_volume(o.mesh);
    if (!o.concave) {
      CHECK(o.convex_parts.size() == 1);
      CHECK(parts_volume == Approx(volume).epsilon(0.02));  // (nearly) convex objects
    } else {
      CHECK(parts_volume > volume * 0.99);
      CHECK(parts_volume < volume * 1.4);  // a tight decomposition, not the hull
    }
  }
}

TEST_CASE("ycb_catalogue: bowl and mug are really hollow") {
  const auto objects = ycb_catalogue();
  for (const char* name : {"bowl", "mug", "banana"}) {
    INFO(name);
    const ObjectModel& o = find_object(objects, name);
    CHECK(o.concave);
    const double hull = signed_volume(convex_hull(o.mesh));
    CHECK(hull > 1.3 * signed_volume(o.mesh));
  }
  const ObjectModel& bowl = find_object(objects, "bowl");
  CHECK(signed_volume(convex_hull(bowl.mesh)) > 5.0 * signed_volume(bowl.mesh));
  const float bz = bounds(bowl.mesh).min().z();                                           // bottom of the bowl
  CHECK(winding_number(bowl.mesh, Vec3(0, 0, bz + 0.030f)) == Approx(0.0).margin(1e-6));  // cavity
  CHECK(winding_number(bowl.mesh, Vec3(0, 0, bz + 0.002f)) == Approx(1.0).margin(1e-6));  // bottom
  const ObjectModel& mug = find_object(objects, "mug");
  const Eigen::AlignedBox3f mb = bounds(mug.mesh);
  const float axis_x = mb.min().x() + 0.040f;  // the body's axis (body radius 40 mm)
  CHECK(signed_volume(convex_hull(mug.mesh)) > 3.0 * signed_volume(mug.mesh));
  CHECK(winding_number(mug.mesh, Vec3(axis_x, 0, 0.0f)) == Approx(0.0).margin(1e-6));  // cavity
  CHECK(winding_number(mug.mesh, Vec3(axis_x, 0, mb.min().z() + 0.003f)) == Approx(1.0).margin(1e-6));
  CHECK(winding_number(mug.mesh, Vec3(axis_x + 0.038f, 0, 0.0f)) == Approx(1.0).margin(1e-6));  // wall
  // Between the handle and the wall there is air.
  CHECK(winding_number(mug.mesh, Vec3(axis_x + 0.052f, 0, 0.0f)) == Approx(0.0).margin(1e-6));
}

TEST_CASE("find_object finds by name and reports unknown names") {
  const auto objects = ycb_catalogue();
  CHECK(find_object(objects, "mug").name == "mug");
  CHECK_THROWS_WITH(find_object(objects, "teapot"), Catch::Contains("teapot") && Catch::Contains("mug"));
}
