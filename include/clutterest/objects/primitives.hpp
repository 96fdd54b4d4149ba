#pragma once
// Procedural watertight meshes: boxes, lofts of (super)elliptical sections (cylinders, bottles),
// revolved profiles (bowls, hollow cans), ellipsoids and swept tubes (banana, mug handle).
// Every mesh is closed, every edge is shared by exactly two faces, and faces are counter-clockwise
// seen from outside (positive signed volume). Units are metres.

#include <cmath>
#include <string>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/geometry/mesh.hpp"

namespace clutterest {

namespace detail {

inline constexpr float kPi = 3.14159265358979323846f;

/// Stitches a sequence of rings into a closed surface. A ring of one vertex is a pole (first or
/// last only); a first/last ring of several vertices is closed with a flat cap around its
/// centroid. Ring j runs counter-clockwise about the direction of travel (ring i -> ring i+1),
/// which makes the faces point outwards.
CLUTTEREST_INLINE TriangleMesh stitch_rings(const std::vector<std::vector<Vec3>>& rings)
#if CLUTTEREST_DEFINE
{
  CLUTTEREST_CHECK(rings.size() >= 2, "stitch_rings: need at least two rings");
  std::size_t m = 0;
  for (std::size_t i = 0; i < rings.size(); ++i) {
    const std::size_t s = rings[i].size();
    const bool end = i == 0 || i + 1 == rings.size();
    CLUTTEREST_CHECK(s == 1 ? end : s >= 3,
                     "stitch_rings: ring " + std::to_string(i) + " must have >= 3 vertices (poles only at the ends)");
    if (s > 1) {
      CLUTTEREST_CHECK(m == 0 || m == s, "stitch_rings: rings must have the same vertex count");
      m = s;
    }
  }
  CLUTTEREST_CHECK(m >= 3, "stitch_rings: no ring with >= 3 vertices");

  std::vector<Vec3> verts;
  std::vector<Eigen::Vector3i> tris;
  std::vector<int> start(rings.size());
  for (std::size_t i = 0; i < rings.size(); ++i) {
    start[i] = static_cast<int>(verts.size());
    for (const auto& v : rings[i]) verts.push_back(v);
  }
  const int mi = static_cast<int>(m);
  auto ring_index = [&](std::size_t i, int j) {
    return rings[i].size() == 1 ? start[i] : start[i] + ((j % mi) + mi) % mi;
  };
  // Caps on open ends.
  int first_cap = -1, last_cap = -1;
  if (rings.front().size() > 1) {
    Vec3 c = Vec3::Zero();
    for (const auto& v : rings.front()) c += v;
    first_cap = static_cast<int>(verts.size());
    verts.push_back(c / static_cast<float>(m));
  }
  if (rings.back().size() > 1) {
    Vec3 c = Vec3::Zero();
    for (const auto& v : rings.back()) c += v;
    last_cap = static_cast<int>(verts.size());
    verts.push_back(c / static_cast<float>(m));
  }
  if (first_cap >= 0) {
    for (int j = 0; j < mi; ++j) tris.emplace_back(first_cap, ring_index(0, j + 1), ring_index(0, j));
  }
  for (std::size_t i = 0; i + 1 < rings.size(); ++i) {
    const bool pole_a = rings[i].size() == 1, pole_b = rings[i + 1].size() == 1;
    for (int j = 0; j < mi; ++j) {
      const int a = ring_index(i, j), b = ring_index(i, j + 1);
      const int c = ring_index(i + 1, j + 1), d = ring_index(i + 1, j);
      if (pole_a) {
        tris.emplace_back(a, c, d);
      } else if (pole_b) {
        tris.emplace_back(a, b, c);
      } else {
        tris.emplace_back(a, b, c);
        tris.emplace_back(a, c, d);
      }
    }
  }
  const std::size_t last = rings.size() - 1;
  if (last_cap >= 0) {
    for (int j = 0; j < mi; ++j) tris.emplace_back(last_cap, ring_index(last, j), ring_index(last, j + 1));
  }
  TriangleMesh mesh;
  mesh.vertices.resize(3, static_cast<Eigen::Index>(verts.size()));
  for (std::size_t k = 0; k < verts.size(); ++k) mesh.vertices.col(static_cast<Eigen::Index>(k)) = verts[k];
  mesh.faces.resize(3, static_cast<Eigen::Index>(tris.size()));
  for (std::size_t k = 0; k < tris.size(); ++k) mesh.faces.col(static_cast<Eigen::Index>(k)) = tris[k];
  return mesh;
}
#else
    ;
#endif

inline void check_segments(int segments, const char* who) {
  CLUTTEREST_CHECK(segments >= 3, std::string(who) + ": segments must be >= 3, got " + std::to_string(segments));
}

}  // namespace detail

/// Axis-aligned box of edge lengths `size`, centred at the origin (8 vertices, 12 faces).
CLUTTEREST_INLINE TriangleMesh make_box(const Vec3& size)
#if CLUTTEREST_DEFINE
{
  CLUTTEREST_CHECK(size.allFinite() && (size.array() > 0.0f).all(), "make_box: size must be positive and finite");
  const Vec3 h = 0.5f * size;
  TriangleMesh m;
  m.vertices.resize(3, 8);
  for (int i = 0; i < 8; ++i) {
    m.vertices.col(i) = Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  }
  m.faces.resize(3, 12);
  m.faces << 0, 0, 4, 4, 0, 0, 2, 2, 0, 0, 1, 1,  //
      2, 3, 5, 7, 1, 5, 7, 6, 4, 6, 3, 7,         //
      3, 1, 7, 6, 5, 4, 3, 7, 6, 2, 7, 5;
  return m;
}
#else
    ;
#endif

/// One cross-section of a loft: the superellipse |x/rx|^e + |y/ry|^e = 1 (e = 2: ellipse) at
/// height z, centred at (cx, cy). rx = ry = 0 at the first or last section makes a pole.
struct LoftSection {
  float z = 0.0f;
  float rx = 0.0f;
  float ry = 0.0f;
  float exponent = 2.0f;
  float cx = 0.0f;
  float cy = 0.0f;
};

/// A closed surface through the sections in order (open ends get flat caps, zero-radius ends
/// become poles). `segments` vertices per section, the first at angle 0 (+x), so with a multiple
/// of 4 the extreme x and y of every section are vertices. The sections must run so that the
/// solid lies on the inner side of a counter-clockwise walk in the (r, z) half-plane from the first
/// section to the last (e.g. bottom to top for a can).
CLUTTEREST_INLINE TriangleMesh make_loft(const std::vector<LoftSection>& sections, int segments = 48)
#if CLUTTEREST_DEFINE
{
  detail::check_segments(segments, "make_loft");
  CLUTTEREST_CHECK(sections.size() >= 2, "make_loft: need at least two sections");
  std::vector<std::vector<Vec3>> rings;
  for (std::size_t i = 0; i < sections.size(); ++i) {
    const LoftSection& s = sections[i];
    CLUTTEREST_CHECK(std::isfinite(s.z) && std::isfinite(s.rx) && std::isfinite(s.ry) && std::isfinite(s.cx) &&
                         std::isfinite(s.cy) && s.exponent > 0.0f,
                     "make_loft: section " + std::to_string(i) + " is not finite");
    const bool end = i == 0 || i + 1 == sections.size();
    if (s.rx == 0.0f && s.ry == 0.0f) {
      CLUTTEREST_CHECK(end, "make_loft: zero-radius section " + std::to_string(i) + " inside the loft");
      rings.push_back({Vec3(s.cx, s.cy, s.z)});
      continue;
    }
    CLUTTEREST_CHECK(s.rx > 0.0f && s.ry > 0.0f, "make_loft: section " + std::to_string(i) + " radii must be positive");
    std::vector<Vec3> ring(static_cast<std::size_t>(segments));
    for (int j = 0; j < segments; ++j) {
      const double a = 2.0 * 3.14159265358979323846 * j / segments;
      const double c = std::cos(a), sn = std::sin(a);
      const double e = 2.0 / s.exponent;
      const double x = (c < 0 ? -1 : 1) * std::pow(std::abs(c), e);
      const double y = (sn < 0 ? -1 : 1) * std::pow(std::abs(sn), e);
      ring[static_cast<std::size_t>(j)] =
          Vec3(static_cast<float>(s.cx + s.rx * x), static_cast<float>(s.cy + s.ry * y), s.z);
    }
    rings.push_back(std::move(ring));
  }
  return detail::stitch_rings(rings);
}
#else
    ;
#endif

/// Surface of revolution about z of the profile points (r, z). A profile from the axis
/// (r = 0) around the solid's cross-section back to the axis gives a closed solid (e.g. a bowl:
/// bottom centre -> outer wall -> rim -> inner wall -> inner bottom centre).
CLUTTEREST_INLINE TriangleMesh make_revolved(const std::vector<Vec2>& profile, int segments = 48)
#if CLUTTEREST_DEFINE
{
  std::vector<LoftSection> sections;
  sections.reserve(profile.size());
  for (const Vec2& rz : profile) {
    CLUTTEREST_CHECK(rz.x() >= 0.0f, "make_revolved: profile radii must be >= 0");
    sections.push_back(LoftSection{rz.y(), rz.x(), rz.x()});
  }
  return make_loft(sections, segments);
}
#else
    ;
#endif

/// Cylinder of `radius` and `height` about z, centred at the origin.
inline TriangleMesh make_cylinder(float radius, float height, int segments = 48) {
  CLUTTEREST_CHECK(radius > 0.0f && height > 0.0f, "make_cylinder: radius and height must be positive");
  const float h = 0.5f * height;
  return make_loft({{-h, radius, radius}, {h, radius, radius}}, segments);
}

/// Ellipsoid of semi-axes `radii`, centred at the origin (poles on z). `rings` latitude steps
/// (even, so that the equator is a ring); `segments` a multiple of 4 puts vertices at the extremes.
CLUTTEREST_INLINE TriangleMesh make_ellipsoid(const Vec3& radii, int segments = 32, int rings = 16)
#if CLUTTEREST_DEFINE
{
  CLUTTEREST_CHECK(radii.allFinite() && (radii.array() > 0.0f).all(),
                   "make_ellipsoid: radii must be positive and finite");
  CLUTTEREST_CHECK(rings >= 2, "make_ellipsoid: rings must be >= 2");
  std::vector<LoftSection> sections;
  for (int i = 0; i <= rings; ++i) {
    const double t = 3.14159265358979323846 * i / rings;  // 0 at the bottom pole
    const float s = (i == 0 || i == rings) ? 0.0f : static_cast<float>(std::sin(t));
    sections.push_back(LoftSection{static_cast<float>(-radii.z() * std::cos(t)), radii.x() * s, radii.y() * s});
  }
  return make_loft(sections, segments);
}
#else
    ;
#endif

/// Sphere of `radius` centred at the origin.
inline TriangleMesh make_sphere(float radius, int segments = 32, int rings = 16) {
  return make_ellipsoid(Vec3::Constant(radius), segments, rings);
}

/// A tube swept along the centre line `centers` with circular cross-sections of `radii` (one per
/// centre). A zero radius at an end makes a pointed (pole) end, otherwise the end is capped flat.
/// Sections are perpendicular to the centre line; their frames are parallel-transported from
/// `up` (projected on the first section's plane), and ring vertex 0 points along that frame axis.
CLUTTEREST_INLINE TriangleMesh make_swept_tube(const std::vector<Vec3>& centers, const std::vector<float>& radii,
                                               int segments = 24, const Vec3& up = Vec3::UnitZ())
#if CLUTTEREST_DEFINE
{
  detail::check_segments(segments, "make_swept_tube");
  CLUTTEREST_CHECK(centers.size() >= 2, "make_swept_tube: need at least two centres");
  CLUTTEREST_CHECK(radii.size() == centers.size(), "make_swept_tube: need one radius per centre, got " +
                                                       std::to_string(radii.size()) + " for " +
                                                       std::to_string(centers.size()));
  const std::size_t n = centers.size();
  std::vector<Vec3> tangent(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 a = centers[i == 0 ? 0 : i - 1];
    const Vec3 b = centers[i + 1 == n ? n - 1 : i + 1];
    const Vec3 t = b - a;
    CLUTTEREST_CHECK(t.allFinite() && t.norm() > 0.0f, "make_swept_tube: repeated or non-finite centres");
    tangent[i] = t.normalized();
  }
  Vec3 normal = up - up.dot(tangent[0]) * tangent[0];
  CLUTTEREST_CHECK(normal.norm() > 1e-6f, "make_swept_tube: `up` is parallel to the first tangent");
  normal.normalize();
  std::vector<std::vector<Vec3>> rings;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) {  // parallel transport: project the previous normal on the new section plane
      normal = normal - normal.dot(tangent[i]) * tangent[i];
      CLUTTEREST_CHECK(normal.norm() > 1e-6f, "make_swept_tube: the centre line turns too sharply");
      normal.normalize();
    }
    const float r = radii[i];
    CLUTTEREST_CHECK(std::isfinite(r) && r >= 0.0f, "make_swept_tube: radii must be finite and >= 0");
    if (r == 0.0f) {
      CLUTTEREST_CHECK(i == 0 || i + 1 == n, "make_swept_tube: zero radius inside the tube");
      rings.push_back({centers[i]});
      continue;
    }
    const Vec3 binormal = tangent[i].cross(normal);
    std::vector<Vec3> ring(static_cast<std::size_t>(segments));
    for (int j = 0; j < segments; ++j) {
      const double a = 2.0 * 3.14159265358979323846 * j / segments;
      ring[static_cast<std::size_t>(j)] =
          centers[i] + r * (static_cast<float>(std::cos(a)) * normal + static_cast<float>(std::sin(a)) * binormal);
    }
    rings.push_back(std::move(ring));
  }
  return detail::stitch_rings(rings);
}
#else
    ;
#endif

}  // namespace clutterest
