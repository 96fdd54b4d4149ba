#pragma once
// The built-in object catalogue: 16 YCB-like objects built procedurally to the published YCB
// dimensions (docs/objects.md) and masses. Every mesh is watertight and outward-oriented, in
// metres, in its own frame: origin at the centre of the bounding box, z up, resting on its
// largest stable face (boxes lie flat with x >= y >= z, bottles lie on their broad side with the
// bottle axis along x, cans, bowl and mug stand upright). Each object carries convex parts for
// physics: the hull for (nearly) convex objects, a procedural decomposition for bowl, mug, banana.

#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/geometry/convex_hull.hpp"
#include "clutterest/geometry/mesh_topology.hpp"
#include "clutterest/objects/object_model.hpp"
#include "clutterest/objects/primitives.hpp"

namespace clutterest {

#if CLUTTEREST_DEFINE
namespace detail {

/// Re-centres mesh and parts on the bounding-box centre of the mesh.
inline void centre_on_bounds(ObjectModel& o) {
  const Vec3 c = bounds(o.mesh).center();
  o.mesh = translated(o.mesh, -c);
  for (auto& p : o.convex_parts) p = translated(p, -c);
}

inline ObjectModel convex_object(std::string name, std::string category, TriangleMesh mesh, float mass) {
  ObjectModel o;
  o.name = std::move(name);
  o.category = std::move(category);
  o.mesh = std::move(mesh);
  o.mass = mass;
  o.concave = false;
  o.convex_parts = {convex_hull(o.mesh)};
  centre_on_bounds(o);
  return o;
}

/// (x, y, z) -> (z, x, y): a bottle built upright along z lies with its axis along x, its width
/// along y and its thickness along z (a rotation, so orientation is kept).
inline TriangleMesh lay_down(const TriangleMesh& m) {
  TriangleMesh out = m;
  out.vertices.row(0) = m.vertices.row(2);
  out.vertices.row(1) = m.vertices.row(0);
  out.vertices.row(2) = m.vertices.row(1);
  return out;
}

/// Vertices [first, first + count) of a mesh as a cloud.
inline Cloud vertex_range(const TriangleMesh& m, Eigen::Index first, Eigen::Index count) {
  return m.vertices.middleCols(first, count);
}

/// Convex hulls of consecutive ring groups of a swept tube built by stitch_rings: `ring_start[i]`
/// and `ring_size[i]` locate ring i in the mesh's vertex array; each part spans `group` ring
/// intervals.
inline std::vector<TriangleMesh> ring_chain_hulls(const TriangleMesh& m, const std::vector<Eigen::Index>& ring_start,
                                                  const std::vector<Eigen::Index>& ring_size, std::size_t group) {
  std::vector<TriangleMesh> parts;
  const std::size_t rings = ring_start.size();
  for (std::size_t i0 = 0; i0 + 1 < rings; i0 += group) {
    const std::size_t i1 = std::min(i0 + group, rings - 1);
    Eigen::Index count = 0;
    for (std::size_t i = i0; i <= i1; ++i) count += ring_size[i];
    Cloud pts(3, count);
    Eigen::Index k = 0;
    for (std::size_t i = i0; i <= i1; ++i) {
      pts.middleCols(k, ring_size[i]) = vertex_range(m, ring_start[i], ring_size[i]);
      k += ring_size[i];
    }
    parts.push_back(convex_hull(pts));
  }
  return parts;
}

/// Convex wedges of a solid of revolution: for each of `sectors` angular sectors and each band
/// of consecutive profile points, the hull of the revolved points. `bands` lists, per band, the
/// profile points (r, z) whose revolution the wedge must contain.
inline std::vector<TriangleMesh> revolved_wedges(const std::vector<std::vector<Vec2>>& bands, int sectors,
                                                 int steps_per_sector) {
  std::vector<TriangleMesh> parts;
  const int total = sectors * steps_per_sector;
  for (int s = 0; s < sectors; ++s) {
    for (const auto& band : bands) {
      Cloud pts(3, static_cast<Eigen::Index>(band.size()) * (steps_per_sector + 1));
      Eigen::Index k = 0;
      for (int j = 0; j <= steps_per_sector; ++j) {
        const double a = 2.0 * 3.14159265358979323846 * (s * steps_per_sector + j) / total;
        for (const Vec2& rz : band) {
          pts.col(k++) =
              Vec3(static_cast<float>(rz.x() * std::cos(a)), static_cast<float>(rz.x() * std::sin(a)), rz.y());
        }
      }
      parts.push_back(convex_hull(pts));
    }
  }
  return parts;
}

inline ObjectModel make_bowl() {
  // YCB 024 bowl: 159 mm diameter, 53 mm high; a thin wall whose outer profile is a quarter
  // ellipse from the flat foot (r = 35 mm) to the vertical rim.
  const float R = 0.0795f, H = 0.053f, rf = 0.035f, t = 0.004f;
  const int samples = 10, segments = 48;
  const double a = R - rf, b = H;
  std::vector<Vec2> outer, inner;
  for (int i = 0; i < samples; ++i) {
    const double th = 0.5 * 3.14159265358979323846 * i / (samples - 1);
    const double r = rf + a * std::sin(th), z = H - b * std::cos(th);
    Eigen::Vector2d n(b * std::sin(th), -a * std::cos(th));  // outward normal of the ellipse
    n.normalize();
    outer.emplace_back(static_cast<float>(r), static_cast<float>(z));
    inner.emplace_back(static_cast<float>(r - t * n.x()), static_cast<float>(z - t * n.y()));
  }
  outer.back() = Vec2(R, H);
  inner.back() = Vec2(R - t, H);
  inner.front() = Vec2(rf, t);
  std::vector<Vec2> profile{Vec2(0.0f, 0.0f)};
  for (const Vec2& p : outer) profile.push_back(p);
  for (auto it = inner.rbegin(); it != inner.rend(); ++it) profile.push_back(*it);
  profile.emplace_back(0.0f, t);

  ObjectModel o;
  o.name = "bowl";
  o.category = "bowl";
  o.mesh = make_revolved(profile, segments);
  o.mass = 0.147f;
  o.concave = true;
  // Wall: 16 sectors x 3 bands of the profile; bottom: one disc.
  std::vector<std::vector<Vec2>> bands;
  for (int i0 = 0; i0 + 1 < samples; i0 += 3) {
    std::vector<Vec2> band;
    for (int i = i0; i <= std::min(i0 + 3, samples - 1); ++i) {
      band.push_back(outer[static_cast<std::size_t>(i)]);
      band.push_back(inner[static_cast<std::size_t>(i)]);
    }
    bands.push_back(band);
  }
  o.convex_parts = revolved_wedges(bands, 16, segments / 16);
  o.convex_parts.push_back(make_cylinder(rf, t, segments));
  o.convex_parts.back() = translated(o.convex_parts.back(), Vec3(0, 0, 0.5f * t));
  centre_on_bounds(o);
  return o;
}

inline ObjectModel make_mug() {
  // YCB 025 mug: body 80 mm diameter, 82 mm high, 4 mm wall, 6 mm bottom; a D-shaped handle
  // (tube of 5.5 mm radius) on +x whose ends sit inside the wall. The mesh is the union of two
  // closed surfaces (body, handle) that overlap only inside the wall.
  const float R = 0.040f, H = 0.082f, t = 0.004f, tb = 0.006f;
  const int segments = 48;
  const TriangleMesh body =
      make_revolved({Vec2(0, 0), Vec2(R, 0), Vec2(R, H), Vec2(R - t, H), Vec2(R - t, tb), Vec2(0, tb)}, segments);
  const float xc = R - 0.003f, zc = 0.046f, ax = 0.030f, az = 0.024f, rt = 0.0055f;
  const int handle_samples = 17, handle_segments = 16;
  std::vector<Vec3> centers;
  std::vector<float> radii;
  for (int i = 0; i < handle_samples; ++i) {
    const double psi = -0.5 * 3.14159265358979323846 + 3.14159265358979323846 * i / (handle_samples - 1);
    centers.emplace_back(static_cast<float>(xc + ax * std::cos(psi)), 0.0f,
                         static_cast<float>(zc + az * std::sin(psi)));
    radii.push_back(rt);
  }
  const TriangleMesh handle = make_swept_tube(centers, radii, handle_segments, Vec3::UnitY());

  ObjectModel o;
  o.name = "mug";
  o.category = "mug";
  o.mesh = merged({body, handle});
  o.mass = 0.118f;
  o.concave = true;
  // Wall: 16 wedges over the full height (their inner foot lies in the bottom plate); bottom
  // plate: a disc; handle: a chain of hulls of consecutive rings.
  o.convex_parts = revolved_wedges({{Vec2(R, 0), Vec2(R, H), Vec2(R - t, 0), Vec2(R - t, H)}}, 16, segments / 16);
  o.convex_parts.push_back(translated(make_cylinder(R, tb, segments), Vec3(0, 0, 0.5f * tb)));
  std::vector<Eigen::Index> start, size;
  for (int i = 0; i < handle_samples; ++i) {
    start.push_back(static_cast<Eigen::Index>(i) * handle_segments);
    size.push_back(handle_segments);
  }
  for (auto& part : ring_chain_hulls(handle, start, size, 2)) o.convex_parts.push_back(std::move(part));
  centre_on_bounds(o);
  return o;
}

inline TriangleMesh banana_tube(float chord, float sagitta, float radius, int samples, int segments) {
  // Centre line: a circular arc in the x-y plane through (+-chord/2, 0) bulging to +y.
  const double rc = (0.25 * chord * chord + sagitta * sagitta) / (2.0 * sagitta);
  const double half = std::asin(0.5 * chord / rc);
  std::vector<Vec3> centers;
  std::vector<float> radii;
  for (int i = 0; i < samples; ++i) {
    // Denser near the tips (Chebyshev spacing); sample (samples - 1) / 2 is the middle.
    const double u = 0.5 - 0.5 * std::cos(3.14159265358979323846 * i / (samples - 1));
    const double beta = -half + 2.0 * half * u;
    centers.emplace_back(static_cast<float>(rc * std::sin(beta)),
                         static_cast<float>(rc * (std::cos(beta) - std::cos(half))), 0.0f);
    const double w = std::abs(2.0 * u - 1.0);
    radii.push_back((i == 0 || i + 1 == samples)
                        ? 0.0f
                        : static_cast<float>(radius * std::sqrt(std::max(0.0, 1.0 - std::pow(w, 4.0)))));
  }
  return make_swept_tube(centers, radii, segments, Vec3::UnitZ());
}

inline ObjectModel make_banana() {
  // YCB 011 banana: 190 mm long, 36 mm thick; a tube of 18 mm radius tapering to pointed tips
  // along a circular arc (35 mm sagitta) lying flat. The chord is solved so that the bounding
  // box is exactly 190 mm long.
  const float length = 0.190f, radius = 0.018f, sagitta = 0.035f;
  const int samples = 25, segments = 16;
  float chord = length;
  TriangleMesh mesh;
  for (int iter = 0; iter < 6; ++iter) {
    mesh = banana_tube(chord, sagitta, radius, samples, segments);
    chord *= length / bounds(mesh).sizes().x();
  }
  mesh = banana_tube(chord, sagitta, radius, samples, segments);
  ObjectModel o;
  o.name = "banana";
  o.category = "banana";
  o.mesh = mesh;
  o.mass = 0.066f;
  o.concave = true;
  std::vector<Eigen::Index> start{0}, size{1};
  for (int i = 1; i + 1 < samples; ++i) {
    start.push_back(1 + static_cast<Eigen::Index>(i - 1) * segments);
    size.push_back(segments);
  }
  start.push_back(1 + static_cast<Eigen::Index>(samples - 2) * segments);
  size.push_back(1);
  o.convex_parts = ring_chain_hulls(mesh, start, size, 2);
  centre_on_bounds(o);
  return o;
}

inline ObjectModel make_mustard_bottle() {
  // YCB 006 mustard bottle: 85 mm wide, 50 mm thick, 175 mm high; an elliptical body with a
  // chamfered base, a tapering shoulder and a nozzle; lies on its broad side.
  const float a = 0.0425f, b = 0.025f;
  const TriangleMesh upright = make_loft({{0.000f, 0.94f * a, 0.90f * b},
                                          {0.005f, a, b},
                                          {0.110f, a, b},
                                          {0.135f, 0.78f * a, 0.82f * b},
                                          {0.150f, 0.016f, 0.014f},
                                          {0.170f, 0.008f, 0.008f},
                                          {0.175f, 0.005f, 0.005f}},
                                         48);
  return convex_object("mustard_bottle", "bottle", lay_down(upright), 0.603f);
}

inline ObjectModel make_bleach_cleanser() {
  // YCB 021 bleach cleanser: 98 mm wide, 65 mm thick, 250 mm high; a rounded-rectangle body
  // (superellipse, exponent 4), a shoulder and a cap; lies on its broad side.
  const float a = 0.049f, b = 0.0325f, e = 4.0f;
  const TriangleMesh upright = make_loft({{0.000f, 0.94f * a, 0.92f * b, e},
                                          {0.006f, a, b, e},
                                          {0.180f, a, b, e},
                                          {0.215f, 0.72f * a, 0.80f * b, e},
                                          {0.228f, 0.016f, 0.016f},
                                          {0.245f, 0.015f, 0.015f},
                                          {0.250f, 0.013f, 0.013f}},
                                         48);
  return convex_object("bleach_cleanser", "bottle", lay_down(upright), 1.131f);
}

}  // namespace detail
#endif  // CLUTTEREST_DEFINE

/// The YCB-like catalogue (16 objects), in a fixed order. Dimensions (bounding box, metres) and
/// masses follow the published YCB values; see docs/objects.md for the table.
CLUTTEREST_INLINE std::vector<ObjectModel> ycb_catalogue()
#if CLUTTEREST_DEFINE
{
  using detail::convex_object;
  std::vector<ObjectModel> c;
  c.push_back(convex_object("master_chef_can", "cylinder", make_cylinder(0.051f, 0.139f), 0.414f));
  c.push_back(convex_object("cracker_box", "box", make_box(Vec3(0.210f, 0.158f, 0.060f)), 0.411f));
  c.push_back(convex_object("sugar_box", "box", make_box(Vec3(0.175f, 0.089f, 0.038f)), 0.514f));
  c.push_back(convex_object("tomato_soup_can", "cylinder", make_cylinder(0.033f, 0.101f), 0.349f));
  c.push_back(detail::make_mustard_bottle());
  c.push_back(convex_object("tuna_fish_can", "cylinder", make_cylinder(0.0425f, 0.033f), 0.171f));
  c.push_back(convex_object("pudding_box", "box", make_box(Vec3(0.110f, 0.089f, 0.035f)), 0.187f));
  c.push_back(convex_object("gelatin_box", "box", make_box(Vec3(0.085f, 0.073f, 0.028f)), 0.097f));
  c.push_back(convex_object("potted_meat_can", "box", make_box(Vec3(0.097f, 0.082f, 0.050f)), 0.370f));
  c.push_back(detail::make_banana());
  c.push_back(convex_object("apple", "fruit", make_ellipsoid(Vec3(0.0375f, 0.0375f, 0.036f)), 0.068f));
  c.push_back(convex_object("orange", "fruit", make_sphere(0.0365f), 0.047f));
  c.push_back(detail::make_bleach_cleanser());
  c.push_back(detail::make_bowl());
  c.push_back(detail::make_mug());
  c.push_back(convex_object("foam_brick", "box", make_box(Vec3(0.075f, 0.050f, 0.050f)), 0.028f));
  return c;
}
#else
    ;
#endif

/// The object called `name`; throws clutterest::Error (listing the names) when there is none.
inline const ObjectModel& find_object(const std::vector<ObjectModel>& objects, std::string_view name) {
  std::string names;
  for (const auto& o : objects) {
    if (o.name == name) return o;
    names += (names.empty() ? "" : ", ") + o.name;
  }
  throw Error("find_object: no object named '" + std::string(name) + "' (have: " + names + ")");
}

}  // namespace clutterest
