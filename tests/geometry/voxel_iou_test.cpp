#include "clutterest/geometry/voxel_iou.hpp"

#include <catch2/catch.hpp>

#include <cmath>

#include "clutterest/geometry/sampling.hpp"
#include "test_meshes.hpp"

using namespace clutterest;
using clutterest::test::box_mesh;
using clutterest::test::sphere_mesh;

TEST_CASE("voxel_iou: boxes on the lattice give the exact analytic IoU", "[geometry][voxel_iou]") {
  // Overlap 0.05 x 0.1 x 0.1 of two 0.1^3 cubes: IoU = 0.5 / 1.5 = 1/3 exactly at voxel 0.01
  // (faces on voxel boundaries, centres never on a face).
  const TriangleMesh a = box_mesh(Vec3(0, 0, 0), Vec3(0.1f, 0.1f, 0.1f));
  const TriangleMesh b = box_mesh(Vec3(0.05f, 0, 0), Vec3(0.15f, 0.1f, 0.1f));
  CHECK(voxel_iou(a, b, 0.01f) == Approx(1.0 / 3.0).epsilon(1e-12));
  CHECK(voxel_iou(a, a, 0.01f) == 1.0);
  // Disjoint.
  CHECK(voxel_iou(a, box_mesh(Vec3(0.2f, 0, 0), Vec3(0.3f, 0.1f, 0.1f)), 0.01f) == 0.0);
  // Nested: 0.05^3 cube inside a 0.1^3 cube.
  CHECK(voxel_iou(a, box_mesh(Vec3(0.02f, 0.03f, 0.04f), Vec3(0.07f, 0.08f, 0.09f)), 0.01f) ==
        Approx(0.125).epsilon(1e-12));
  const VoxelGridSpec spec = voxel_grid_spec(bounds(a), 0.01f);
  const VoxelGrid g = voxelize_solid(a, spec);
  CHECK(g.count() == 1000);
  CHECK(g.open_columns == 0);
  CHECK(g.volume() == Approx(1e-3).epsilon(1e-6));  // (0.01f is not 0.01)
}

TEST_CASE("voxel_iou: off-lattice boxes within the voxel tolerance", "[geometry][voxel_iou]") {
  // a = [0, 0.1] x [0, 0.08] x [0, 0.06]; b shifted by (0.031, 0.017, -0.012).
  const Vec3 size(0.1f, 0.08f, 0.06f), shift(0.031f, 0.017f, -0.012f);
  const TriangleMesh a = box_mesh(Vec3(0.0013f, 0.0021f, 0.0007f), Vec3(0.0013f, 0.0021f, 0.0007f) + size);
  const TriangleMesh b =
      box_mesh(Vec3(0.0013f, 0.0021f, 0.0007f) + shift, Vec3(0.0013f, 0.0021f, 0.0007f) + shift + size);
  const double vol = 0.1 * 0.08 * 0.06;
  const double inter = (0.1 - 0.031) * (0.08 - 0.017) * (0.06 - 0.012);
  const double iou = inter / (2 * vol - inter);
  // Error bound ~ (surface / volume) * voxel / 2 relative; at 1 mm that is ~3 %; at 0.5 mm 1.5 %.
  CHECK(voxel_iou(a, b, 0.001f) == Approx(iou).epsilon(0.02));
  CHECK(voxel_iou(a, b, 0.0005f) == Approx(iou).epsilon(0.01));
  CHECK(voxel_iou_cells(a, b, 64) == Approx(iou).epsilon(0.04));
}

TEST_CASE("voxel_iou: a cube against itself rotated by 45 degrees is 1/sqrt(2)", "[geometry][voxel_iou]") {
  const TriangleMesh a = box_mesh(Vec3(-0.05f, -0.05f, -0.05f), Vec3(0.05f, 0.05f, 0.05f));
  const TriangleMesh b = transformed(a, pose_from_xyz_yaw(Vec3::Zero(), float(M_PI / 4)));
  CHECK(voxel_iou(a, b, 0.001f) == Approx(1.0 / std::sqrt(2.0)).epsilon(0.01));
  // 90 degrees: the same cube.
  const TriangleMesh c = transformed(a, pose_from_xyz_yaw(Vec3::Zero(), float(M_PI / 2)));
  CHECK(voxel_iou(a, c, 0.001f) == Approx(1.0).epsilon(1e-3));
}

TEST_CASE("voxelize_solid: sphere volume and tilted box volume", "[geometry][voxel_iou]") {
  const TriangleMesh s = sphere_mesh(Vec3(0.01f, -0.02f, 0.03f), 0.05f, 32, 64);
  const VoxelGrid g = voxelize_solid(s, voxel_grid_spec(bounds(s), 0.001f));
  CHECK(g.open_columns == 0);
  CHECK(g.volume() == Approx(signed_volume(s)).epsilon(0.01));
  // A box tilted about x and y (faces not vertical): volume is preserved.
  Pose tilt = Pose::Identity();
  tilt.linear() = (Eigen::AngleAxisf(0.4f, Vec3::UnitX()) * Eigen::AngleAxisf(-0.3f, Vec3::UnitY())).toRotationMatrix();
  const TriangleMesh box = transformed(box_mesh(Vec3(0, 0, 0), Vec3(0.1f, 0.05f, 0.03f)), tilt);
  const VoxelGrid gb = voxelize_solid(box, voxel_grid_spec(bounds(box), 0.0007f));
  CHECK(gb.open_columns == 0);
  CHECK(gb.volume() == Approx(1.5e-4).epsilon(0.02));
}

TEST_CASE("voxelize_solid: rays through edges and vertices never leak", "[geometry][voxel_iou]") {
  // Faces, edges and vertices of this box sit exactly on voxel-centre columns ((k + 0.5) v,
  // exact in binary with v = 1/64).
  const float v = 1.0f / 64.0f;
  const TriangleMesh a = box_mesh(Vec3(0.5f * v, 0.5f * v, 0.0f), Vec3(5.5f * v, 4.5f * v, 10 * v));
  const VoxelGrid g = voxelize_solid(a, voxel_grid_spec(bounds(a), v));
  CHECK(g.open_columns == 0);
  // Half-open per axis: 5 columns in x and 4 in y (exactly one of each boundary pair), 10 in z.
  CHECK(g.count() == 5 * 4 * 10);
  // A fine UV sphere with the pole on a column centre.
  const TriangleMesh s = sphere_mesh(Vec3(0.5f * v, 0.5f * v, 0.5f * v), 2.5f * v, 16, 32);
  const VoxelGrid gs = voxelize_solid(s, voxel_grid_spec(bounds(s), v));
  CHECK(gs.open_columns == 0);
}

TEST_CASE("voxelize_solid: overlapping parts count as their union, cavities are empty", "[geometry][voxel_iou]") {
  const TriangleMesh a = box_mesh(Vec3(0, 0, 0), Vec3(0.1f, 0.1f, 0.1f));
  const TriangleMesh b = box_mesh(Vec3(0.05f, 0.05f, 0.05f), Vec3(0.15f, 0.15f, 0.15f));
  const TriangleMesh u = merged(a, b);
  const VoxelGrid g = voxelize_solid(u, voxel_grid_spec(bounds(u), 0.01f));
  CHECK(g.count() == 2000 - 125);
  // A hollow box: inner box with reversed orientation.
  TriangleMesh inner = box_mesh(Vec3(0.02f, 0.02f, 0.02f), Vec3(0.08f, 0.08f, 0.08f));
  inner.faces.row(1).swap(inner.faces.row(2));
  const TriangleMesh hollow = merged(a, inner);
  const VoxelGrid gh = voxelize_solid(hollow, voxel_grid_spec(bounds(hollow), 0.01f));
  CHECK(gh.count() == 1000 - 216);
  CHECK(gh.open_columns == 0);
}

TEST_CASE("voxel_iou: open meshes are reported", "[geometry][voxel_iou]") {
  TriangleMesh open = box_mesh(Vec3(0, 0, 0), Vec3(0.1f, 0.1f, 0.1f));
  open.faces = open.faces.rightCols(10).eval();  // drop the bottom face (the first two triangles)
  const VoxelGrid g = voxelize_solid(open, voxel_grid_spec(bounds(open), 0.01f));
  CHECK(g.open_columns == 100);
}

TEST_CASE("voxel_iou: point clouds (occupied voxels)", "[geometry][voxel_iou]") {
  Cloud a(3, 4), b(3, 3);
  // a occupies voxels (0,0,0), (1,0,0) twice, (0,0,5); b occupies (1,0,0), (2,0,0), (0,0,5).
  a << 0.05f, 0.15f, 0.19f, 0.01f,  //
      0.05f, 0.05f, 0.01f, 0.01f,   //
      0.05f, 0.05f, 0.01f, 0.51f;
  b << 0.11f, 0.25f, 0.02f,  //
      0.02f, 0.03f, 0.02f,   //
      0.02f, 0.03f, 0.52f;
  CHECK(voxel_iou(a, b, 0.1f) == Approx(2.0 / 4.0));
  CHECK(voxel_iou(a, a, 0.1f) == 1.0);
  // Dense samples of the same sphere with different seeds: nearly the same voxels.
  const TriangleMesh s = sphere_mesh(Vec3::Zero(), 0.05f);
  const double iou = voxel_iou(sample_surface(s, 50000, 1), sample_surface(s, 50000, 2), 0.005f);
  CHECK(iou > 0.9);
  // Matches the dense-grid version.
  const Cloud pa = sample_surface(s, 2000, 3), pb = sample_surface(s, 2000, 4);
  Eigen::AlignedBox3f box = bounds(pa);
  box.extend(bounds(pb));
  const VoxelGridSpec spec = voxel_grid_spec(box, 0.01f);
  CHECK(voxel_iou(voxelize_points(pa, spec), voxelize_points(pb, spec)) ==
        Approx(voxel_iou(pa, pb, 0.01f)).epsilon(1e-12));
}

TEST_CASE("voxel_iou: bad input throws clutterest::Error", "[geometry][voxel_iou]") {
  const TriangleMesh a = box_mesh(Vec3(0, 0, 0), Vec3(0.1f, 0.1f, 0.1f));
  CHECK_THROWS_AS(voxel_iou(a, a, 0.0f), Error);
  CHECK_THROWS_AS(voxel_iou(a, a, std::nanf("")), Error);
  CHECK_THROWS_AS(voxel_iou(a, a, 1e-6f), Error);  // 10^15 voxels
  CHECK_THROWS_AS(voxel_iou(a, TriangleMesh{}, 0.01f), Error);
  const TriangleMesh tiny = box_mesh(Vec3(0.001f, 0.001f, 0.001f), Vec3(0.002f, 0.002f, 0.002f));
  CHECK_THROWS_AS(voxel_iou(tiny, tiny, 0.1f), Error);  // no voxel centre inside either
  CHECK_THROWS_AS(voxel_iou(Cloud(3, 0), Cloud::Zero(3, 1), 0.1f), Error);
  CHECK_THROWS_AS(voxel_iou(Cloud::Zero(3, 1), Cloud::Zero(3, 1), -0.1f), Error);
  const VoxelGrid g1(voxel_grid_spec(bounds(a), 0.01f)), g2(voxel_grid_spec(bounds(a), 0.02f));
  CHECK_THROWS_AS(voxel_iou(g1, g2), Error);
}

TEST_CASE("voxelize_solid: closed meshes stay closed under random poses", "[geometry][voxel_iou]") {
  // Coarse lattice-aligned vertices make ray-vertex and ray-edge coincidences frequent.
  Rng rng(9);
  const float v = 1.0f / 32.0f;
  const TriangleMesh s = sphere_mesh(Vec3::Zero(), 4 * v, 8, 16);
  for (int trial = 0; trial < 30; ++trial) {
    Pose pose = Pose::Identity();
    if (trial % 2 == 0) {
      pose.linear() =
          Eigen::AngleAxisf(float(rng.uniform(0, 6.3)),
                            Vec3(float(rng.normal()), float(rng.normal()), float(rng.normal())).normalized())
              .toRotationMatrix();
    }
    pose.translation() = v * Vec3(float(rng.below(8)), float(rng.below(8)), float(rng.below(8)));
    const TriangleMesh m = transformed(s, pose);
    const VoxelGrid g = voxelize_solid(m, voxel_grid_spec(bounds(m), v));
    REQUIRE(g.open_columns == 0);
    CHECK(g.volume() == Approx(signed_volume(m)).epsilon(0.25));
  }
}
