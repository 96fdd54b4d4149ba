#pragma once
// Test fixtures for the memory tests (core and PCL):
//  - MeshWorld: meshes with scripted poses, rendered exactly by the z-buffer rasteriser from the
//    top-down camera (a World: observe() renders, execute() is not used by the tracker tests);
//  - ReferenceRegistration: a TEST DOUBLE for the Registration concept (nearest neighbours from
//    the core kd-tree + Eigen::umeyama on the matched pairs, coarse to fine). The library itself
//    registers through PCL (pcl/registration.hpp); this double lets the core tests run without
//    PCL;
//  - coverage(): share of a true mesh's surface within a distance of a cloud.

#include <Eigen/Geometry>

#include <cstdint>
#include <numeric>
#include <vector>

#include "clutterest/core/random.hpp"
#include "clutterest/explore/world.hpp"
#include "clutterest/geometry/chamfer.hpp"
#include "clutterest/geometry/kdtree.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/geometry/registration.hpp"
#include "clutterest/geometry/sampling.hpp"
#include "clutterest/objects/primitives.hpp"
#include "clutterest/sensing/rasterizer.hpp"

namespace memory_test {
using namespace clutterest;

/// A registration test surface without symmetry: a box with a smaller box on one corner,
/// `n` points sampled with `seed`.
inline Cloud asymmetric_surface(Eigen::Index n, std::uint64_t seed) {
  const TriangleMesh big = make_box(Vec3(0.08f, 0.05f, 0.04f));
  const TriangleMesh small =
      transformed(make_box(Vec3(0.03f, 0.02f, 0.03f)), pose_from_xyz_yaw(Vec3(0.02f, 0.01f, 0.03f), 0.0f));
  return sample_surface(merged(big, small), n, seed);
}

/// An upright object resting on the table: mesh in its own frame (centred on its bounds).
struct Placed {
  TriangleMesh mesh;  ///< object frame, bounds centred at the origin
  Pose pose;          ///< object -> world
  bool present = true;

  static Placed at(TriangleMesh m, float x, float y, float yaw) {
    const Eigen::AlignedBox3f b = bounds(m);
    const Vec3 c = b.center();
    for (Eigen::Index i = 0; i < m.vertices.cols(); ++i) m.vertices.col(i) -= c;
    Placed p;
    p.mesh = std::move(m);
    p.pose = pose_from_xyz_yaw(Vec3(x, y, 0.5f * b.sizes().z()), yaw);
    return p;
  }
  TriangleMesh world_mesh() const { return transformed(mesh, pose); }
  /// Moves the object by `dx, dy` and turns it by `dyaw` about its own vertical axis; returns the
  /// world-frame motion (new pose = motion * old pose).
  Pose move(float dx, float dy, float dyaw) {
    const Pose old = pose;
    pose = pose_from_xyz_yaw(pose.translation() + Vec3(dx, dy, 0.0f), 0.0f) *
           Pose(Eigen::AngleAxisf(dyaw, Vec3::UnitZ())) * Pose(pose.linear());
    return pose * old.inverse(Eigen::Isometry);
  }
};

struct MeshWorld {
  Camera camera = Camera::top_down();
  std::vector<Placed> objects;
  bool shuffle_ids = true;
  std::uint64_t seed = 7;
  int observations = 0;

  Observation observe() {
    std::vector<TriangleMesh> meshes;
    for (const auto& o : objects) meshes.push_back(o.present ? o.world_mesh() : TriangleMesh{});
    const RenderedFrame f = render(camera, meshes);
    std::vector<std::uint16_t> ids(objects.size());
    std::iota(ids.begin(), ids.end(), std::uint16_t{1});
    if (shuffle_ids) {
      Rng rng(derive_seed(seed, static_cast<std::uint64_t>(observations)));
      for (std::size_t i = ids.size(); i > 1; --i) std::swap(ids[i - 1], ids[rng.below(i)]);
    }
    ++observations;
    Observation obs;
    obs.camera = camera;
    obs.depth = f.depth;
    obs.mask = f.mask;
    for (auto& m : obs.mask.data)
      if (m > 0) m = ids[static_cast<std::size_t>(m - 1)];
    last_ids = ids;
    return obs;
  }
  /// Mask id of object k in the last observation.
  int id_of(std::size_t k) const { return last_ids[k]; }
  std::vector<std::uint16_t> last_ids;
};

/// Test double for the Registration concept (see the file comment).
struct ReferenceRegistration {
  std::vector<float> stages = {0.02f, 0.008f, 0.004f};  ///< max correspondence distance per stage
  int iterations = 100;                                 ///< per stage

  RegistrationResult align(const Cloud& source, const Cloud& target, const Pose& guess) const {
    const KdTree tree(target);
    Pose t = guess;
    RegistrationResult r;
    Eigen::Matrix3Xd a(3, source.cols()), b(3, source.cols());
    for (float d : stages) {
      for (int it = 0; it < iterations; ++it) {
        Eigen::Index n = 0;
        for (Eigen::Index i = 0; i < source.cols(); ++i) {
          const Vec3 p = t * Vec3(source.col(i));
          const Neighbor nb = tree.nearest(p);
          if (nb.squared_distance > d * d) continue;
          a.col(n) = p.cast<double>();
          b.col(n) = tree.points().col(nb.index).cast<double>();
          ++n;
        }
        if (n < 3) return r;  // not converged
        const Eigen::Matrix4d m = Eigen::umeyama(a.leftCols(n), b.leftCols(n), false);
        const Pose step(m.cast<float>());
        t = step * t;
        if (step.translation().norm() < 1e-6f && rotation_angle(step) < 1e-6f) break;
      }
    }
    double sum = 0.0;
    Eigen::Index n = 0;
    for (Eigen::Index i = 0; i < source.cols(); ++i) {
      const Neighbor nb = tree.nearest(t * Vec3(source.col(i)));
      if (nb.squared_distance <= stages.back() * stages.back()) sum += nb.squared_distance, ++n;
    }
    r.transform = t;
    r.converged = n >= 3;
    r.fitness = n > 0 ? sum / static_cast<double>(n) : r.fitness;
    return r;
  }
};
static_assert(Registration<ReferenceRegistration>);

/// Share of `n` uniform samples of `mesh` lying within `distance` of `cloud`.
inline double coverage(const TriangleMesh& mesh, const Cloud& cloud, float distance, Eigen::Index n = 4000) {
  const Cloud s = sample_surface(mesh, n, 99);
  const KdTree tree(cloud);
  const Eigen::VectorXf d = nearest_distances(s, tree);
  return static_cast<double>((d.array() <= distance).count()) / static_cast<double>(n);
}

}  // namespace memory_test
