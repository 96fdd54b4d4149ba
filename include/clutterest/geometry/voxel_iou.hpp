#pragma once
// Voxel intersection-over-union of two shapes: solid volumes of closed meshes (what the scale
// labels use: label 1 when IoU(alpha * Y_hat, Y) >= 0.75, the paper's Eq. 2) and occupied voxels of
// point clouds.
//
// Solids are voxelised on a regular grid by casting one ray along +z through the centre of every
// voxel column and accumulating the winding number of the faces it crosses (+1 entering through
// a down-facing face, -1 leaving through an up-facing one); a voxel is inside when the winding
// number at its centre is > 0. Winding numbers (rather than parity) make overlapping closed
// parts (a mesh merged from intersecting primitives) count as their union. Rays through shared
// edges and vertices are resolved by a symbolic perturbation of the ray (the "top-left" rule of
// rasterisers), evaluated identically for both faces of an edge, so a closed mesh never leaks.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "clutterest/core/types.hpp"
#include "clutterest/geometry/mesh.hpp"

namespace clutterest {

/// A regular grid: voxel (i, j, k) spans origin + voxel * [i, i+1) x [j, j+1) x [k, k+1).
struct VoxelGridSpec {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< m, corner of voxel (0, 0, 0)
  double voxel = 0.0;                                ///< m, edge length
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();    ///< voxels along x, y, z

  bool operator==(const VoxelGridSpec& o) const { return origin == o.origin && voxel == o.voxel && dims == o.dims; }
  /// Centre of voxel (i, j, k) in metres.
  Eigen::Vector3d center(int i, int j, int k) const {
    return origin + voxel * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
  }
};

/// Largest grid the voxel functions accept (voxels, 2^28 = 32 MiB of bits per grid).
inline constexpr std::int64_t kMaxVoxels = std::int64_t{1} << 28;

/// The grid of voxel size `voxel` covering `box`, aligned to the global lattice (origin a
/// multiple of the voxel size), so a shape is voxelised the same way whatever it is compared to.
inline VoxelGridSpec voxel_grid_spec(const Eigen::AlignedBox3f& box, float voxel) {
  CLUTTEREST_CHECK(std::isfinite(voxel) && voxel > 0.0f,
                   "voxel_grid_spec: voxel size must be finite and > 0, got " + std::to_string(voxel));
  CLUTTEREST_CHECK(!box.isEmpty() && box.min().allFinite() && box.max().allFinite(),
                   "voxel_grid_spec: box is empty or not finite");
  VoxelGridSpec g;
  g.voxel = voxel;
  std::int64_t total = 1;
  for (int d = 0; d < 3; ++d) {
    const double lo = std::floor(static_cast<double>(box.min()[d]) / g.voxel);
    const double hi = std::floor(static_cast<double>(box.max()[d]) / g.voxel) + 1.0;
    const double n = hi - lo;
    CLUTTEREST_CHECK(n <= static_cast<double>(kMaxVoxels),
                     "voxel_grid_spec: voxel size " + std::to_string(voxel) + " is too small for the box");
    g.origin[d] = lo * g.voxel;
    g.dims[d] = static_cast<int>(n);
    total *= g.dims[d];
    CLUTTEREST_CHECK(total <= kMaxVoxels, "voxel_grid_spec: grid of voxel size " + std::to_string(voxel) +
                                              " has more than 2^28 voxels; use a larger voxel");
  }
  return g;
}

/// Occupancy of a VoxelGridSpec, one bit per voxel: column (i, j) is a run of 64-bit words,
/// bit k of the run is voxel (i, j, k).
struct VoxelGrid {
  VoxelGridSpec spec;
  int words_per_column = 0;
  std::vector<std::uint64_t> bits;
  /// Columns whose ray ended with a non-zero winding number: 0 for a closed mesh; more means
  /// holes or inconsistent orientation (those columns are filled only between crossings).
  std::int64_t open_columns = 0;

  explicit VoxelGrid(const VoxelGridSpec& s = VoxelGridSpec()) : spec(s) {
    words_per_column = (s.dims.z() + 63) / 64;
    bits.assign(static_cast<std::size_t>(s.dims.x()) * s.dims.y() * words_per_column, 0);
  }

  std::size_t column(int i, int j) const {
    return (static_cast<std::size_t>(j) * spec.dims.x() + i) * words_per_column;
  }
  bool occupied(int i, int j, int k) const { return (bits[column(i, j) + k / 64] >> (k % 64)) & 1u; }
  void set(int i, int j, int k) { bits[column(i, j) + k / 64] |= std::uint64_t{1} << (k % 64); }
  /// Sets voxels k0 .. k1 - 1 of column (i, j).
  void set_range(int i, int j, int k0, int k1) {
    std::uint64_t* col = bits.data() + column(i, j);
    for (int k = k0; k < k1;) {
      const int w = k / 64, b = k % 64;
      const int n = std::min(64 - b, k1 - k);
      const std::uint64_t mask = (n == 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << n) - 1)) << b;
      col[w] |= mask;
      k += n;
    }
  }
  /// Number of occupied voxels.
  std::int64_t count() const {
    std::int64_t c = 0;
    for (std::uint64_t w : bits) c += std::popcount(w);
    return c;
  }
  /// Occupied volume (m^3).
  double volume() const { return static_cast<double>(count()) * std::pow(spec.voxel, 3); }
};

namespace detail {

// Edge function of p against the directed 2D edge a -> b (> 0: p on the left), evaluated from a
// canonical endpoint order so that the two faces sharing an edge get exactly opposite values.
inline double edge_function(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const bool swap = b.x() < a.x() || (b.x() == a.x() && b.y() < a.y());
  const Eigen::Vector2d& u = swap ? b : a;
  const Eigen::Vector2d& v = swap ? a : b;
  const double e = (v.x() - u.x()) * (p.y() - u.y()) - (v.y() - u.y()) * (p.x() - u.x());
  return swap ? -e : e;
}

// Whether a point exactly on edge a -> b (of a counter-clockwise triangle) counts as inside:
// the answer for the point moved by (eps, eps^2), so every point is in exactly one face of a
// planar fan or strip.
inline bool edge_owns_boundary(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const double dx = b.x() - a.x(), dy = b.y() - a.y();
  return dy < 0.0 || (dy == 0.0 && dx > 0.0);
}

struct ColumnHit {
  std::int64_t column;
  float z;
  int winding;  // +1 entering (down-facing face), -1 leaving (up-facing face)
  bool operator<(const ColumnHit& o) const { return column < o.column || (column == o.column && z < o.z); }
};

}  // namespace detail

/// The solid interior of `mesh` on grid `spec`: voxels whose centre has winding number > 0.
/// Meant for closed meshes (TriangleMesh convention: counter-clockwise seen from outside);
/// result.open_columns reports rays that did not close.
namespace detail {
inline VoxelGrid voxelize_solid_unchecked(const TriangleMesh& mesh, const VoxelGridSpec& spec);
}

inline VoxelGrid voxelize_solid(const TriangleMesh& mesh, const VoxelGridSpec& spec) {
  check_mesh(mesh, "voxelize_solid: mesh");
  CLUTTEREST_CHECK(spec.voxel > 0.0 && (spec.dims.array() > 0).all(),
                   "voxelize_solid: grid spec is empty (use voxel_grid_spec)");
  return detail::voxelize_solid_unchecked(mesh, spec);
}

/// (The work of voxelize_solid, for validated input.)
inline VoxelGrid detail::voxelize_solid_unchecked(const TriangleMesh& mesh, const VoxelGridSpec& spec) {
  VoxelGrid grid(spec);
  const double v = spec.voxel;
  const int nx = spec.dims.x(), ny = spec.dims.y(), nz = spec.dims.z();
  std::vector<detail::ColumnHit> hits;
  hits.reserve(static_cast<std::size_t>(nx) * ny / 2 + 16);

  auto index = [](double x, int n) {  // clamped in double first: no int overflow
    return static_cast<int>(std::clamp(x, -1.0, static_cast<double>(n)));
  };
  // Every vertex in column units: u = (x - origin) / voxel - 0.5, so column i's centre is u = i.
  Eigen::Matrix2Xd uv(2, mesh.num_vertices());
  for (Eigen::Index k = 0; k < mesh.num_vertices(); ++k) {
    uv(0, k) = (static_cast<double>(mesh.vertices(0, k)) - spec.origin.x()) / v - 0.5;
    uv(1, k) = (static_cast<double>(mesh.vertices(1, k)) - spec.origin.y()) / v - 0.5;
  }
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const int a = mesh.faces(0, f), b = mesh.faces(1, f), c = mesh.faces(2, f);
    // Columns whose centre lies in the face's x-y bounds (widened by 1e-7 voxel against
    // rounding: the exact inside test below has the last word). Most faces of a fine mesh
    // contain no column centre and stop here.
    const double umin = std::min({uv(0, a), uv(0, b), uv(0, c)});
    const double umax = std::max({uv(0, a), uv(0, b), uv(0, c)});
    const int i0 = std::max(0, index(std::ceil(umin - 1e-7), nx));
    const int i1 = std::min(nx - 1, index(std::floor(umax + 1e-7), nx));
    if (i0 > i1) continue;
    const double vmin = std::min({uv(1, a), uv(1, b), uv(1, c)});
    const double vmax = std::max({uv(1, a), uv(1, b), uv(1, c)});
    const int j0 = std::max(0, index(std::ceil(vmin - 1e-7), ny));
    const int j1 = std::min(ny - 1, index(std::floor(vmax + 1e-7), ny));
    if (j0 > j1) continue;
    Eigen::Vector2d p[3];
    double z[3];
    for (int k = 0; k < 3; ++k) {
      const auto vert = mesh.vertices.col(mesh.faces(k, f));
      p[k] = Eigen::Vector2d(vert.x(), vert.y());
      z[k] = vert.z();
    }
    // Projected orientation: > 0 up-facing (counter-clockwise from above), < 0 down-facing.
    const double area2 = detail::edge_function(p[0], p[1], p[2]);
    if (area2 == 0.0) continue;  // vertical or degenerate: no ray crosses it transversally
    const int winding = area2 > 0.0 ? -1 : +1;
    if (area2 < 0.0) {  // make it counter-clockwise for the inside test
      std::swap(p[1], p[2]);
      std::swap(z[1], z[2]);
    }
    const bool own0 = detail::edge_owns_boundary(p[1], p[2]);  // edge opposite vertex 0
    const bool own1 = detail::edge_owns_boundary(p[2], p[0]);
    const bool own2 = detail::edge_owns_boundary(p[0], p[1]);
    for (int j = j0; j <= j1; ++j) {
      const double y = spec.origin.y() + (j + 0.5) * v;
      for (int i = i0; i <= i1; ++i) {
        const Eigen::Vector2d q(spec.origin.x() + (i + 0.5) * v, y);
        const double w0 = detail::edge_function(p[1], p[2], q);
        const double w1 = detail::edge_function(p[2], p[0], q);
        const double w2 = detail::edge_function(p[0], p[1], q);
        const bool in =
            (w0 > 0.0 || (w0 == 0.0 && own0)) && (w1 > 0.0 || (w1 == 0.0 && own1)) && (w2 > 0.0 || (w2 == 0.0 && own2));
        if (!in) continue;
        const double zq = (w0 * z[0] + w1 * z[1] + w2 * z[2]) / (w0 + w1 + w2);
        hits.push_back({static_cast<std::int64_t>(j) * nx + i, static_cast<float>(zq), winding});
      }
    }
  }

  // Group the hits by column (counting sort), then order each column's few hits by z.
  std::vector<std::uint32_t> start(static_cast<std::size_t>(nx) * ny + 1, 0);
  for (const auto& hit : hits) ++start[static_cast<std::size_t>(hit.column) + 1];
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  {
    std::vector<detail::ColumnHit> grouped(hits.size());
    std::vector<std::uint32_t> next(start.begin(), start.end() - 1);
    for (const auto& hit : hits) grouped[next[static_cast<std::size_t>(hit.column)]++] = hit;
    hits.swap(grouped);
  }
  for (std::size_t c = 0; c + 1 < start.size(); ++c) {
    if (start[c + 1] - start[c] > 1) {
      std::sort(hits.begin() + start[c], hits.begin() + start[c + 1]);
    }
  }
  // Sweep each column upwards; fill voxel centres between crossings where the winding is > 0.
  auto first_voxel_at_or_above = [&](double zz) {
    return static_cast<int>(std::clamp(std::ceil((zz - spec.origin.z()) / v - 0.5), 0.0, static_cast<double>(nz)));
  };
  for (std::size_t h = 0; h < hits.size();) {
    const std::int64_t c = hits[h].column;
    const int i = static_cast<int>(c % nx), j = static_cast<int>(c / nx);
    int w = 0;
    for (; h < hits.size() && hits[h].column == c; ++h) {
      w += hits[h].winding;
      const bool next_in_column = h + 1 < hits.size() && hits[h + 1].column == c;
      if (w > 0 && next_in_column) {
        // Centres zc with z_h <= zc < z_{h+1}.
        const int k0 = first_voxel_at_or_above(hits[h].z);
        const int k1 = first_voxel_at_or_above(hits[h + 1].z);
        if (k1 > k0) grid.set_range(i, j, k0, k1);
      }
    }
    if (w != 0) ++grid.open_columns;
  }
  return grid;
}

/// The voxels of `spec` that contain at least one point of `cloud` (points outside the grid are
/// ignored).
inline VoxelGrid voxelize_points(const Cloud& cloud, const VoxelGridSpec& spec) {
  check_cloud(cloud, "voxelize_points: cloud");
  CLUTTEREST_CHECK(spec.voxel > 0.0 && (spec.dims.array() > 0).all(),
                   "voxelize_points: grid spec is empty (use voxel_grid_spec)");
  VoxelGrid grid(spec);
  for (Eigen::Index p = 0; p < cloud.cols(); ++p) {
    const Eigen::Vector3d r = ((cloud.col(p).cast<double>() - spec.origin) / spec.voxel).array().floor();
    if ((r.array() < 0.0).any() || (r.array() >= spec.dims.cast<double>().array()).any()) continue;
    grid.set(static_cast<int>(r.x()), static_cast<int>(r.y()), static_cast<int>(r.z()));
  }
  return grid;
}

/// |A and B| / |A or B| of two grids of the same spec. Throws when both are empty.
inline double voxel_iou(const VoxelGrid& a, const VoxelGrid& b) {
  CLUTTEREST_CHECK(a.spec == b.spec, "voxel_iou: the two grids have different specs");
  std::int64_t inter = 0, uni = 0;
  for (std::size_t w = 0; w < a.bits.size(); ++w) {
    inter += std::popcount(a.bits[w] & b.bits[w]);
    uni += std::popcount(a.bits[w] | b.bits[w]);
  }
  CLUTTEREST_CHECK(uni > 0, "voxel_iou: both shapes occupy no voxel at voxel size " + std::to_string(a.spec.voxel) +
                                "; use a smaller voxel");
  return static_cast<double>(inter) / static_cast<double>(uni);
}

/// Volumetric IoU of the solids bounded by closed meshes `a` and `b` (metres), voxelised at
/// `voxel` metres on a common grid over both bounding boxes. The error is of the order of
/// (surface area x voxel) / volume: a 64-voxel grid across an object gives about 1-2 %.
inline double voxel_iou(const TriangleMesh& a, const TriangleMesh& b, float voxel) {
  Eigen::AlignedBox3f box = bounds(a);  // (validates both meshes)
  box.extend(bounds(b));
  const VoxelGridSpec spec = voxel_grid_spec(box, voxel);
  return voxel_iou(detail::voxelize_solid_unchecked(a, spec), detail::voxelize_solid_unchecked(b, spec));
}

/// As above with the voxel size chosen so that the larger extent of the two shapes' common
/// bounding box spans `cells` voxels (e.g. 64).
inline double voxel_iou_cells(const TriangleMesh& a, const TriangleMesh& b, int cells) {
  CLUTTEREST_CHECK(cells > 0 && cells <= 4096,
                   "voxel_iou_cells: cells must be in [1, 4096], got " + std::to_string(cells));
  Eigen::AlignedBox3f box = bounds(a);
  box.extend(bounds(b));
  const float extent = box.sizes().maxCoeff();
  CLUTTEREST_CHECK(extent > 0.0f, "voxel_iou_cells: the meshes have zero extent");
  return voxel_iou(a, b, extent / static_cast<float>(cells));
}

/// IoU of the sets of voxels (edge `voxel`, on the global lattice of multiples of `voxel`)
/// occupied by the points of `a` and of `b`: a surface IoU, not a volume one.
inline double voxel_iou(const Cloud& a, const Cloud& b, float voxel) {
  check_cloud(a, "voxel_iou: cloud a");
  check_cloud(b, "voxel_iou: cloud b");
  CLUTTEREST_CHECK(std::isfinite(voxel) && voxel > 0.0f,
                   "voxel_iou: voxel size must be finite and > 0, got " + std::to_string(voxel));
  // Sparse: sorted unique keys of the occupied voxels, 21 bits per axis.
  constexpr std::int64_t half = std::int64_t{1} << 20;
  auto keys = [&](const Cloud& c, const char* name) {
    std::vector<std::uint64_t> out(static_cast<std::size_t>(c.cols()));
    for (Eigen::Index p = 0; p < c.cols(); ++p) {
      std::uint64_t key = 0;
      for (int d = 0; d < 3; ++d) {
        const double q = std::floor(static_cast<double>(c(d, p)) / voxel);
        CLUTTEREST_CHECK(q >= -half && q < half,
                         std::string("voxel_iou: cloud ") + name + " spans more than 2^21 voxels per axis");
        key = (key << 21) | static_cast<std::uint64_t>(static_cast<std::int64_t>(q) + half);
      }
      out[static_cast<std::size_t>(p)] = key;
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  };
  const std::vector<std::uint64_t> ka = keys(a, "a"), kb = keys(b, "b");
  std::size_t inter = 0;
  for (std::size_t i = 0, j = 0; i < ka.size() && j < kb.size();) {
    if (ka[i] < kb[j]) {
      ++i;
    } else if (kb[j] < ka[i]) {
      ++j;
    } else {
      ++inter, ++i, ++j;
    }
  }
  return static_cast<double>(inter) / static_cast<double>(ka.size() + kb.size() - inter);
}

}  // namespace clutterest
