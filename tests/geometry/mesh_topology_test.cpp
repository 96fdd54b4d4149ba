#include <catch2/catch.hpp>

#include "clutterest/geometry/mesh_topology.hpp"
#include "clutterest/objects/primitives.hpp"

using namespace clutterest;

TEST_CASE("mesh_topology: a box is watertight") {
  const TriangleMesh box = make_box(Vec3(1, 2, 3));
  const MeshTopology t = mesh_topology(box);
  CHECK(t.edges == 18);
  CHECK(t.watertight());
  CHECK(is_watertight(box));
  CHECK(is_closed(box));  // agrees with geometry/mesh.hpp
}

TEST_CASE("mesh_topology: holes, flipped faces, non-manifold edges, degenerate faces") {
  const TriangleMesh box = make_box(Vec3(1, 1, 1));
  TriangleMesh open = box;
  open.faces.conservativeResize(3, 11);
  CHECK(mesh_topology(open).boundary_edges == 3);
  CHECK_FALSE(is_watertight(open));

  TriangleMesh flip = box;
  std::swap(flip.faces(1, 4), flip.faces(2, 4));
  CHECK(mesh_topology(flip).inconsistent_edges == 3);
  CHECK_FALSE(is_watertight(flip));

  TriangleMesh extra = box;
  extra.faces.conservativeResize(3, 13);
  extra.faces.col(12) = box.faces.col(0);
  CHECK(mesh_topology(extra).non_manifold_edges == 3);

  TriangleMesh degenerate = box;
  degenerate.faces.conservativeResize(3, 13);
  degenerate.faces.col(12) = Eigen::Vector3i(0, 0, 1);
  CHECK(mesh_topology(degenerate).degenerate_faces == 1);
  CHECK_FALSE(is_watertight(degenerate));
}

TEST_CASE("flipped and translated") {
  const TriangleMesh box = make_box(Vec3(1, 2, 3));
  CHECK(signed_volume(flipped(box)) == Approx(-6.0));
  CHECK(is_watertight(flipped(box)));
  const TriangleMesh moved = translated(box, Vec3(1, 2, 3));
  CHECK(signed_volume(moved) == Approx(6.0));
  CHECK(bounds(moved).center().isApprox(Vec3(1, 2, 3)));
}
