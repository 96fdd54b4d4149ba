#pragma once
// Training and evaluation views in the paper's manner: one target object with a random
// anisotropic scale deformation, in a random resting pose, among neighbouring objects, seen by
// the top-down camera through the same rasteriser the simulator uses (occlusion by neighbours
// and by itself), with depth noise.
//
// Placement is fast and non-penetrating: every object rests on a face of its convex hull
// (chosen with probability ~ the solid angle it subtends from the centre of mass, unstable
// faces rejected), and is dropped vertically onto a height field of the table and the objects
// already placed, so neighbours lean against or lie on the target as in a heap. Deterministic
// for a seed.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/geometry/convex_hull.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/objects/object_model.hpp"
#include "clutterest/sensing/camera.hpp"
#include "clutterest/sensing/rasterizer.hpp"

namespace clutterest {

struct ViewSettings {
  float deformation_sigma = 0.1f;  ///< scale factor per axis = clamp(1 + N(0, sigma^2))
  float deformation_min = 0.75f;
  float deformation_max = 1.3f;
  float workspace_half = 0.3f;  ///< target centre uniform in [-h, h]^2 (world x, y)
  int min_neighbors = 0;
  int max_neighbors = 6;
  float neighbor_near = 0.45f;  ///< neighbour distance = (r_target + r_neighbour) * U(near, far)
  float neighbor_far = 1.15f;
  float depth_noise = 0.001f;          ///< depth noise sigma, metres
  int min_points = 60;                 ///< minimum visible points of the target
  float min_visible_fraction = 0.25f;  ///< visible pixels with / without neighbours
  float height_cell = 0.004f;          ///< cell of the placement height field, metres
  int max_attempts = 20;               ///< re-draws (with derived seeds) when a view is rejected
  Camera camera = Camera::top_down();
  RenderSettings render;

  // Variety beyond the paper's views (all off by default; each adds random draws only when on).
  float upright_probability = 0.0f;  ///< rest in the catalogue's upright orientation (random yaw)
  /// > 0: per view, a top-down camera at height U(min, max) above a point within
  /// camera_offset of the target (x, y), focal lengths scaled by U(focal_min, focal_max).
  float camera_height_min = 0.0f, camera_height_max = 0.0f;
  float camera_offset = 0.3f;
  float focal_scale_min = 1.0f, focal_scale_max = 1.0f;
  float noise_free_probability = 0.0f;  ///< exact depth
  float depth_noise_max = 0.0f;         ///< > depth_noise: sigma ~ U(depth_noise, depth_noise_max)
  /// A heap instead: heap_min..heap_max neighbours at (r_t + r_n) U(heap_near, heap_far); each
  /// is placed before the target with probability under_probability (the target then lies on
  /// it); the target may keep as little as heap_min_visible of its pixels.
  float heap_probability = 0.0f;
  int heap_min_neighbors = 3, heap_max_neighbors = 10;
  float heap_near = 0.15f, heap_far = 0.8f;
  float under_probability = 0.3f;
  float heap_min_visible = 0.1f;
  /// A target that lies on others is tilted with this probability, by U(0, tilt_max) radians
  /// about a random horizontal axis through its centre (the heaps of the simulator hold cans,
  /// boxes and bowls at 30-60 degrees on top of others; a resting pose alone never does).
  float tilt_probability = 0.0f;
  float tilt_max = 1.0471976f;

  /// The paper's training views (the defaults).
  static ViewSettings paper() { return {}; }
  /// The shipped model's training views: half the paper's, half heaps (heavy occlusion, targets
  /// lying on others), upright and resting poses, camera heights 0.7-1.25 m, focal lengths
  /// x 0.8-1.25, depth exact or with sigma 0.5-2 mm.
  static ViewSettings varied() {
    ViewSettings s;
    s.upright_probability = 0.25f;
    s.camera_height_min = 0.7f;
    s.camera_height_max = 1.25f;
    s.focal_scale_min = 0.8f;
    s.focal_scale_max = 1.25f;
    s.noise_free_probability = 0.25f;
    s.depth_noise = 0.0005f;
    s.depth_noise_max = 0.002f;
    s.heap_probability = 0.5f;
    return s;
  }
  /// varied() with the targets that lie on others tilted half of the time, by up to 60 degrees.
  static ViewSettings tilted() {
    ViewSettings s = varied();
    s.tilt_probability = 0.5f;
    return s;
  }
  /// Held-out views outside varied(): a coarse sensor (camera 1.35-1.6 m, focal x 0.6-0.75,
  /// 3-4.4 mm pixels at the table), depth noise 2.5-3.5 mm, half upright, heaps as in varied().
  static ViewSettings shifted() {
    ViewSettings s = varied();
    s.upright_probability = 0.5f;
    s.camera_height_min = 1.35f;
    s.camera_height_max = 1.6f;
    s.focal_scale_min = 0.6f;
    s.focal_scale_max = 0.75f;
    s.noise_free_probability = 0.0f;
    s.depth_noise = 0.0025f;
    s.depth_noise_max = 0.0035f;
    return s;
  }
  /// By name: "paper", "varied" or "shifted"; throws for another name.
  static ViewSettings named(const std::string& name) {
    if (name == "paper") return paper();
    if (name == "varied") return varied();
    if (name == "shifted") return shifted();
    if (name == "tilted") return tilted();
    throw Error("view profile '" + name + "' is not one of paper, varied, shifted, tilted");
  }
};

/// One rendered view of a target object.
struct View {
  std::uint64_t seed = 0;
  int object = -1;  ///< index in the object list
  std::string name, category;
  Vec3 deformation = Vec3::Ones();      ///< anisotropic scale applied in the object's own frame
  Pose pose = Pose::Identity();         ///< deformed object frame -> world
  TriangleMesh mesh;                    ///< the true (deformed, posed) target surface, world frame
  std::vector<TriangleMesh> neighbors;  ///< world frame
  Cloud partial;                        ///< visible target points, world frame (with depth noise)
  Camera camera;                        ///< the crop of the top-down camera that was rendered
  DepthImage depth;                     ///< noisy depth of the crop
  InstanceMask mask;                    ///< 1 = target, 2.. = neighbours, 0 = table/background
  float visible_fraction = 1.0f;        ///< target pixels with neighbours / without
};

namespace detail {

/// Volume centroid of a closed mesh (falls back to the vertex mean when degenerate).
inline Vec3 volume_centroid(const TriangleMesh& m) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double vol = 0.0;
  for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = m.vertices.col(m.faces(0, f)).cast<double>();
    const Eigen::Vector3d b = m.vertices.col(m.faces(1, f)).cast<double>();
    const Eigen::Vector3d d = m.vertices.col(m.faces(2, f)).cast<double>();
    const double v = a.dot(b.cross(d)) / 6.0;
    vol += v;
    c += v * (a + b + d) / 4.0;
  }
  if (std::abs(vol) < 1e-15) return m.vertices.rowwise().mean();
  return (c / vol).cast<float>();
}

/// Uniform direction on the unit sphere.
inline Vec3 random_direction(Rng& rng) {
  for (;;) {
    const Vec3 v(static_cast<float>(rng.normal()), static_cast<float>(rng.normal()), static_cast<float>(rng.normal()));
    const float n = v.norm();
    if (n > 1e-6f) return v / n;
  }
}

/// A random resting orientation of `mesh` (its own frame): the rotation that puts a stable hull
/// face down (normal -> -z), then a random yaw.
CLUTTEREST_INLINE Mat3 resting_rotation(const TriangleMesh& mesh, const TriangleMesh& hull, Rng& rng)
#if CLUTTEREST_DEFINE
{
  const Vec3 com = volume_centroid(mesh);
  const Cloud normals = face_normals(hull);
  auto plane_offset = [&](Eigen::Index f) { return normals.col(f).dot(hull.vertices.col(hull.faces(0, f))); };
  auto inside = [&](Eigen::Index f, const Vec3& p) {  // p on the plane of f, inside triangle f?
    const Vec3 a = hull.vertices.col(hull.faces(0, f)), b = hull.vertices.col(hull.faces(1, f)),
               c = hull.vertices.col(hull.faces(2, f));
    const Vec3 n = normals.col(f);
    return (b - a).cross(p - a).dot(n) >= -1e-9f && (c - b).cross(p - b).dot(n) >= -1e-9f &&
           (a - c).cross(p - c).dot(n) >= -1e-9f;
  };
  Vec3 down = -Vec3::UnitZ();
  for (int attempt = 0; attempt < 64; ++attempt) {
    const Vec3 u = random_direction(rng);
    // The hull face hit by the ray com + t u.
    Eigen::Index hit = -1;
    float best = std::numeric_limits<float>::infinity();
    for (Eigen::Index f = 0; f < hull.num_faces(); ++f) {
      const float nu = normals.col(f).dot(u);
      if (nu <= 1e-6f) continue;
      const float t = (plane_offset(f) - normals.col(f).dot(com)) / nu;
      if (t >= 0.0f && t < best) {
        best = t;
        hit = f;
      }
    }
    if (hit < 0) continue;
    // Stable when the centre of mass projects inside the (coplanar) face.
    const Vec3 n = normals.col(hit);
    const float off = plane_offset(hit);
    const Vec3 proj = com - (n.dot(com) - off) * n;
    bool stable = false;
    for (Eigen::Index f = 0; f < hull.num_faces() && !stable; ++f) {
      if (normals.col(f).dot(n) > 0.9999f && std::abs(plane_offset(f) - off) < 1e-5f && inside(f, proj)) stable = true;
    }
    if (stable) {
      down = n;
      break;
    }
  }
  const Mat3 tilt = Eigen::Quaternionf::FromTwoVectors(down, -Vec3::UnitZ()).toRotationMatrix();
  const float yaw = static_cast<float>(rng.uniform(-3.14159265358979, 3.14159265358979));
  return Eigen::AngleAxisf(yaw, Vec3::UnitZ()).toRotationMatrix() * tilt;
}
#else
    ;
#endif

/// Top surface of the scene on a grid: the highest z over each cell (0 = table).
struct HeightField {
  Vec2 lo = Vec2::Zero();
  float cell = 0.004f;
  int w = 0, h = 0;
  std::vector<float> z;

  HeightField(const Vec2& centre, float half, float c) : cell(c) {
    lo = centre - Vec2::Constant(half);
    w = h = static_cast<int>(std::ceil(2.0f * half / c));
    z.assign(static_cast<std::size_t>(w) * h, 0.0f);
  }
  // Calls f(index, z) for every cell covered by the mesh (cell centres inside a triangle's
  // projection, and the cells of the vertices), with the surface height there.
  template <class F>
  void cover(const TriangleMesh& m, F&& f) const {
    for (Eigen::Index v = 0; v < m.num_vertices(); ++v) {
      const int u = static_cast<int>(std::floor((m.vertices(0, v) - lo.x()) / cell));
      const int t = static_cast<int>(std::floor((m.vertices(1, v) - lo.y()) / cell));
      if (u >= 0 && t >= 0 && u < w && t < h) f(static_cast<std::size_t>(t) * w + u, m.vertices(2, v));
    }
    for (Eigen::Index k = 0; k < m.num_faces(); ++k) {
      const Vec3 a = m.vertices.col(m.faces(0, k)), b = m.vertices.col(m.faces(1, k)),
                 c = m.vertices.col(m.faces(2, k));
      const float det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
      if (std::abs(det) < 1e-12f) continue;  // vertical face: covered by its edges' neighbours
      const float xmin = std::min({a.x(), b.x(), c.x()}), xmax = std::max({a.x(), b.x(), c.x()});
      const float ymin = std::min({a.y(), b.y(), c.y()}), ymax = std::max({a.y(), b.y(), c.y()});
      const int u0 = std::max(0, static_cast<int>(std::ceil((xmin - lo.x()) / cell - 0.5f)));
      const int u1 = std::min(w - 1, static_cast<int>(std::floor((xmax - lo.x()) / cell - 0.5f)));
      const int t0 = std::max(0, static_cast<int>(std::ceil((ymin - lo.y()) / cell - 0.5f)));
      const int t1 = std::min(h - 1, static_cast<int>(std::floor((ymax - lo.y()) / cell - 0.5f)));
      for (int t = t0; t <= t1; ++t)
        for (int u = u0; u <= u1; ++u) {
          const float px = lo.x() + (static_cast<float>(u) + 0.5f) * cell;
          const float py = lo.y() + (static_cast<float>(t) + 0.5f) * cell;
          const float l1 = ((b.x() - px) * (c.y() - py) - (c.x() - px) * (b.y() - py)) / det;
          const float l2 = ((c.x() - px) * (a.y() - py) - (a.x() - px) * (c.y() - py)) / det;
          const float l3 = 1.0f - l1 - l2;
          if (l1 < 0.0f || l2 < 0.0f || l3 < 0.0f) continue;
          f(static_cast<std::size_t>(t) * w + u, l1 * a.z() + l2 * b.z() + l3 * c.z());
        }
    }
  }
  /// Raises the field to the top surface of a placed mesh.
  void add(const TriangleMesh& m) {
    cover(m, [&](std::size_t i, float zz) { z[i] = std::max(z[i], zz); });
  }
  /// The height by which a mesh whose lowest point is at z = 0 must be lifted so that it rests
  /// on the field without penetrating it.
  float drop_height(const TriangleMesh& m) const {
    std::vector<float> bottom(z.size(), std::numeric_limits<float>::infinity());
    std::vector<std::size_t> touched;
    cover(m, [&](std::size_t i, float zz) {
      if (!std::isfinite(bottom[i])) touched.push_back(i);
      bottom[i] = std::min(bottom[i], zz);
    });
    float lift = 0.0f;
    for (std::size_t i : touched) lift = std::max(lift, z[i] - bottom[i]);
    return lift;
  }
};

/// A deformed object in a resting orientation, lowest point at z = 0, footprint centred at 0.
struct RestingObject {
  TriangleMesh mesh;  ///< world orientation, centred in x, y, bottom at z = 0
  Pose pose;          ///< deformed object frame -> that placement
  Vec3 deformation;
  float radius = 0.0f;  ///< circumscribed radius of the footprint
};

CLUTTEREST_INLINE RestingObject rest_object(const ObjectModel& model, const ViewSettings& s, Rng& rng)
#if CLUTTEREST_DEFINE
{
  RestingObject r;
  for (int k = 0; k < 3; ++k)
    r.deformation[k] = std::clamp(static_cast<float>(1.0 + rng.normal(0.0, s.deformation_sigma)), s.deformation_min,
                                  s.deformation_max);
  const TriangleMesh deformed = scaled(model.mesh, r.deformation);
  Mat3 rot;
  if (s.upright_probability > 0.0f && rng.uniform() < s.upright_probability) {
    const float yaw = static_cast<float>(rng.uniform(-3.14159265358979, 3.14159265358979));
    rot = Eigen::AngleAxisf(yaw, Vec3::UnitZ()).toRotationMatrix();
  } else {
    rot = resting_rotation(deformed, convex_hull(deformed.vertices), rng);
  }
  Pose p = Pose::Identity();
  p.linear() = rot;
  Cloud v = rot * deformed.vertices;
  const Vec3 lo = v.rowwise().minCoeff(), hi = v.rowwise().maxCoeff();
  const Vec3 shift(-0.5f * (lo.x() + hi.x()), -0.5f * (lo.y() + hi.y()), -lo.z());
  p.translation() = shift;
  r.pose = p;
  r.mesh.vertices = v.colwise() + shift;
  r.mesh.faces = deformed.faces;
  r.radius = r.mesh.vertices.topRows<2>().colwise().norm().maxCoeff();
  return r;
}
#else
    ;
#endif

inline void translate(RestingObject& r, const Vec3& t) {
  r.mesh.vertices.colwise() += t;
  r.pose.pretranslate(t);
}

/// Rotates `r` by `angle` about the horizontal axis at `heading` through its box centre, then
/// puts it back with its footprint centred where it was and its lowest point at its old height.
inline void tilt(RestingObject& r, float angle, float heading) {
  const Vec3 lo = r.mesh.vertices.rowwise().minCoeff(), hi = r.mesh.vertices.rowwise().maxCoeff();
  const Vec3 centre = 0.5f * (lo + hi);
  const Mat3 rot = Eigen::AngleAxisf(angle, Vec3(std::cos(heading), std::sin(heading), 0.0f)).toRotationMatrix();
  r.mesh.vertices = (rot * (r.mesh.vertices.colwise() - centre)).colwise() + centre;
  Pose about = Pose::Identity();
  about.linear() = rot;
  about.translation() = centre - rot * centre;
  r.pose = about * r.pose;
  const Vec3 nlo = r.mesh.vertices.rowwise().minCoeff(), nhi = r.mesh.vertices.rowwise().maxCoeff();
  translate(r,
            Vec3(centre.x() - 0.5f * (nlo.x() + nhi.x()), centre.y() - 0.5f * (nlo.y() + nhi.y()), lo.z() - nlo.z()));
  r.radius = (r.mesh.vertices.topRows<2>().colwise() - Vec2(centre.x(), centre.y())).colwise().norm().maxCoeff();
}

/// The crop of `camera` that covers the world box [lo, hi] plus `margin` pixels: the same rays
/// as the full camera over that window.
inline Camera crop_camera(const Camera& camera, const Vec3& lo, const Vec3& hi, int margin) {
  const Pose w2c = camera.camera_to_world.inverse(Eigen::Isometry);
  float u0 = std::numeric_limits<float>::infinity(), v0 = u0, u1 = -u0, v1 = -u0;
  for (int i = 0; i < 8; ++i) {
    const Vec3 p((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
    const Vec3 c = w2c * p;
    if (c.z() <= 1e-3f) continue;
    const Vec3 uv = camera.project(c);
    u0 = std::min(u0, uv.x());
    u1 = std::max(u1, uv.x());
    v0 = std::min(v0, uv.y());
    v1 = std::max(v1, uv.y());
  }
  const auto& k = camera.intrinsics;
  const int a = std::clamp(static_cast<int>(std::floor(u0)) - margin, 0, k.width - 1);
  const int b = std::clamp(static_cast<int>(std::ceil(u1)) + margin, a, k.width - 1);
  const int c = std::clamp(static_cast<int>(std::floor(v0)) - margin, 0, k.height - 1);
  const int d = std::clamp(static_cast<int>(std::ceil(v1)) + margin, c, k.height - 1);
  Camera out = camera;
  out.intrinsics.width = b - a + 1;
  out.intrinsics.height = d - c + 1;
  out.intrinsics.cx = k.cx - static_cast<float>(a);
  out.intrinsics.cy = k.cy - static_cast<float>(c);
  return out;
}

inline std::size_t count_instance(const InstanceMask& m, std::uint16_t id) {
  return static_cast<std::size_t>(std::count(m.data.begin(), m.data.end(), id));
}

}  // namespace detail

/// One view of a random target from `objects`, deterministic for `seed` (see the file comment).
/// `target` >= 0 forces the target object. Throws when no acceptable view is found.
CLUTTEREST_INLINE View sample_view(const std::vector<ObjectModel>& objects, const ViewSettings& s, std::uint64_t seed,
                                   int target = -1)
#if CLUTTEREST_DEFINE
{
  CLUTTEREST_CHECK(!objects.empty(), "sample_view: no objects");
  CLUTTEREST_CHECK(target < static_cast<int>(objects.size()),
                   "sample_view: target index " + std::to_string(target) + " out of range");
  CLUTTEREST_CHECK(s.min_neighbors >= 0 && s.max_neighbors >= s.min_neighbors,
                   "sample_view: need 0 <= min_neighbors <= max_neighbors");
  CLUTTEREST_CHECK(s.neighbor_near > 0.0f && s.neighbor_far >= s.neighbor_near,
                   "sample_view: need 0 < neighbor_near <= neighbor_far");
  CLUTTEREST_CHECK(s.workspace_half >= 0.0f && s.height_cell > 0.0f && s.max_attempts >= 1,
                   "sample_view: invalid workspace, height cell or attempts");
  CLUTTEREST_CHECK(s.heap_min_neighbors >= 0 && s.heap_max_neighbors >= s.heap_min_neighbors && s.heap_near > 0.0f &&
                       s.heap_far >= s.heap_near,
                   "sample_view: need 0 <= heap_min_neighbors <= heap_max_neighbors, 0 < heap_near <= heap_far");
  CLUTTEREST_CHECK(
      s.camera_height_max <= 0.0f || (s.camera_height_min > 0.0f && s.camera_height_max >= s.camera_height_min &&
                                      s.focal_scale_min > 0.0f && s.focal_scale_max >= s.focal_scale_min),
      "sample_view: need 0 < camera_height_min <= camera_height_max, 0 < focal_scale_min <= focal_scale_max");
  CLUTTEREST_CHECK(s.depth_noise >= 0.0f, "sample_view: depth_noise must be >= 0");
  CLUTTEREST_CHECK(
      s.tilt_probability >= 0.0f && s.tilt_probability <= 1.0f && s.tilt_max >= 0.0f && std::isfinite(s.tilt_max),
      "sample_view: need tilt_probability in [0, 1] and a finite tilt_max >= 0");
  for (int attempt = 0; attempt < s.max_attempts; ++attempt) {
    Rng rng(derive_seed(seed, static_cast<std::uint64_t>(attempt)));
    View view;
    view.seed = seed;
    view.object = target >= 0 ? target : static_cast<int>(rng.below(objects.size()));
    const ObjectModel& model = objects[static_cast<std::size_t>(view.object)];
    view.name = model.name;
    view.category = model.category;
    detail::RestingObject t = detail::rest_object(model, s, rng);
    const Vec2 c(static_cast<float>(rng.uniform(-s.workspace_half, s.workspace_half)),
                 static_cast<float>(rng.uniform(-s.workspace_half, s.workspace_half)));
    detail::translate(t, Vec3(c.x(), c.y(), 0.0f));
    const bool heap = s.heap_probability > 0.0f && rng.uniform() < s.heap_probability;
    const int lo_n = heap ? s.heap_min_neighbors : s.min_neighbors;
    const int hi_n = heap ? s.heap_max_neighbors : s.max_neighbors;
    const float d_near = heap ? s.heap_near : s.neighbor_near, d_far = heap ? s.heap_far : s.neighbor_far;
    const int n = lo_n + static_cast<int>(rng.below(static_cast<std::uint64_t>(hi_n - lo_n + 1)));
    // Neighbours drawn first; in a heap some are placed before the target, which lies on them.
    std::vector<detail::RestingObject> others;
    std::vector<std::uint8_t> under;
    for (int j = 0; j < n; ++j) {
      const ObjectModel& other = objects[rng.below(objects.size())];
      detail::RestingObject o = detail::rest_object(other, s, rng);
      const float ang = static_cast<float>(rng.uniform(0.0, 6.283185307179586));
      const float dist = (t.radius + o.radius) * static_cast<float>(rng.uniform(d_near, d_far));
      detail::translate(o, Vec3(c.x() + dist * std::cos(ang), c.y() + dist * std::sin(ang), 0.0f));
      under.push_back(heap && rng.uniform() < s.under_probability);
      others.push_back(std::move(o));
    }
    detail::HeightField field(c, 0.45f, s.height_cell);
    auto drop = [&](detail::RestingObject& o) {
      detail::translate(o, Vec3(0.0f, 0.0f, field.drop_height(o.mesh) + 1e-4f));
      field.add(o.mesh);
    };
    for (int j = 0; j < n; ++j)
      if (under[static_cast<std::size_t>(j)]) drop(others[static_cast<std::size_t>(j)]);
    if (std::find(under.begin(), under.end(), 1) != under.end()) {
      if (s.tilt_probability > 0.0f && rng.uniform() < s.tilt_probability) {
        const float angle = static_cast<float>(rng.uniform(0.0, s.tilt_max));
        detail::tilt(t, angle, static_cast<float>(rng.uniform(0.0, 6.283185307179586)));
      }
      drop(t);
    } else {
      field.add(t.mesh);  // on the table
    }
    for (int j = 0; j < n; ++j)
      if (!under[static_cast<std::size_t>(j)]) drop(others[static_cast<std::size_t>(j)]);
    std::vector<TriangleMesh> world{t.mesh};
    for (const auto& o : others) {
      world.push_back(o.mesh);
      view.neighbors.push_back(o.mesh);
    }
    view.deformation = t.deformation;
    view.pose = t.pose;
    view.mesh = t.mesh;
    Camera camera = s.camera;
    if (s.camera_height_max > 0.0f) {
      const float h = static_cast<float>(rng.uniform(s.camera_height_min, s.camera_height_max));
      camera = Camera::top_down(h);
      camera.camera_to_world.translation().head<2>() =
          c + Vec2(static_cast<float>(rng.uniform(-s.camera_offset, s.camera_offset)),
                   static_cast<float>(rng.uniform(-s.camera_offset, s.camera_offset)));
      const float f = static_cast<float>(rng.uniform(s.focal_scale_min, s.focal_scale_max));
      camera.intrinsics = s.camera.intrinsics;
      camera.intrinsics.fx *= f;
      camera.intrinsics.fy *= f;
    }
    float sigma = s.depth_noise;
    if (s.depth_noise_max > s.depth_noise) sigma = static_cast<float>(rng.uniform(s.depth_noise, s.depth_noise_max));
    if (s.noise_free_probability > 0.0f && rng.uniform() < s.noise_free_probability) sigma = 0.0f;
    const Vec3 lo = t.mesh.vertices.rowwise().minCoeff(), hi = t.mesh.vertices.rowwise().maxCoeff();
    view.camera = detail::crop_camera(camera, lo, hi, 4);
    RenderedFrame frame = render(view.camera, world, {}, s.render);
    const std::size_t with = detail::count_instance(frame.mask, 1);
    std::size_t alone = with;
    if (n > 0) alone = detail::count_instance(render(view.camera, {t.mesh}, {}, s.render).mask, 1);
    view.visible_fraction = alone > 0 ? static_cast<float>(with) / static_cast<float>(alone) : 0.0f;
    const float min_visible = heap ? s.heap_min_visible : s.min_visible_fraction;
    if (static_cast<int>(with) < s.min_points || view.visible_fraction < min_visible) continue;
    if (sigma > 0.0f)
      add_depth_noise(frame.depth, sigma, derive_seed(seed, 1000 + static_cast<std::uint64_t>(attempt)));
    view.depth = std::move(frame.depth);
    view.mask = std::move(frame.mask);
    view.partial = depth_to_cloud(view.depth, view.camera, &view.mask, 1);
    if (view.partial.cols() < s.min_points) continue;
    return view;
  }
  CLUTTEREST_CHECK(false, "sample_view: no acceptable view after " + std::to_string(s.max_attempts) +
                              " attempts (seed " + std::to_string(seed) + ")");
  return {};
}
#else
    ;
#endif

}  // namespace clutterest
