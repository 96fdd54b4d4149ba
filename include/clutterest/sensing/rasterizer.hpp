#pragma once
// Exact z-buffer rasteriser: world-frame triangle meshes seen by a pinhole Camera
// (sensing/camera.hpp, OpenCV convention) -> depth (z in the camera frame, metres), instance
// masks (mesh k -> id k + 1, table and background 0) and a flat-shaded colour image.
//
// Sampling: one sample per pixel at its centre, pixel centres at integer coordinates (the
// convention of Camera::unproject). Coverage uses edge functions on vertices snapped to 1/4096
// pixel with exact integer arithmetic and the top-left fill rule, so triangles that share an edge
// cover every pixel exactly once. Depth is exact, not interpolated: for the plane n . p = h of a
// triangle (camera frame) the ray through pixel (u, v) meets it at 1 / z = n . d(u, v) / h with
// d = ((u - cx) / fx, (v - cy) / fy, 1), an affine function of (u, v) evaluated per pixel.
// Triangles are clipped against the near plane and a guard band around the image.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/image.hpp"
#include "clutterest/core/random.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/sensing/camera.hpp"

namespace clutterest {

struct RenderSettings {
  bool render_table = true;        ///< the table: the square |x|, |y| <= half extent at z = 0, id 0
  float table_half_extent = 0.6f;  ///< metres
  Rgb background{24, 24, 32};      ///< colour where nothing is hit (depth 0, id 0)
  Rgb table_color{150, 140, 125};
  Vec3 light_dir{0.3f, -0.2f, 1.0f};  ///< world frame, towards the light (normalised here)
  float ambient = 0.35f;              ///< shade = ambient + (1 - ambient) * max(0, n . l)
  float near_plane = 0.01f;           ///< metres; geometry closer to the camera is clipped away
  bool cull_back_faces = true;        ///< skip faces seen from behind (closed, outward meshes)
};

struct RenderedFrame {
  DepthImage depth;   ///< z in the camera frame (metres), 0 where nothing is hit
  InstanceMask mask;  ///< mesh k -> k + 1; table and background -> 0
  ColorImage color;   ///< flat-shaded
};

/// A distinct, deterministic colour for instance k (golden-ratio hue steps).
inline Rgb instance_color(std::size_t k) {
  const double h = std::fmod(0.11 + 0.618033988749895 * static_cast<double>(k), 1.0) * 6.0;
  const double s = 0.65, v = 0.95;
  const int i = static_cast<int>(h);
  const double f = h - i;
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (i % 6) {
    case 0:
      r = v;
      g = t;
      b = p;
      break;
    case 1:
      r = q;
      g = v;
      b = p;
      break;
    case 2:
      r = p;
      g = v;
      b = t;
      break;
    case 3:
      r = p;
      g = q;
      b = v;
      break;
    case 4:
      r = t;
      g = p;
      b = v;
      break;
    default:
      r = v;
      g = p;
      b = q;
      break;
  }
  auto byte = [](double x) { return static_cast<std::uint8_t>(std::lround(255.0 * x)); };
  return Rgb{byte(r), byte(g), byte(b)};
}

#if CLUTTEREST_DEFINE
namespace detail {

/// Rasteriser state for one frame: inverse-depth buffer, ids, colours.
class FrameRasterizer {
 public:
  /// Draws into `frame` (its buffers are reused when they already have the camera's size).
  FrameRasterizer(const Camera& camera, const RenderSettings& settings, RenderedFrame& frame)
      : k_(camera.intrinsics), settings_(settings), w_(k_.width), h_(k_.height), frame_(frame) {
    reset(frame_.depth, 0.0f);  // holds 1 / z until finish()
    reset(frame_.mask, std::uint16_t{0});
    reset(frame_.color, settings.background);
    const Pose world_to_camera = camera.camera_to_world.inverse(Eigen::Isometry);
    r_ = world_to_camera.linear();
    t_ = world_to_camera.translation();
    light_ = settings.light_dir.normalized();
    // Clip planes a . p >= 0 in the camera frame: near, then a guard band one image wide around
    // the image (keeps snapped coordinates small).
    const double gu = static_cast<double>(w_), gv = static_cast<double>(h_);
    planes_[0] = {0.0, 0.0, 1.0, -static_cast<double>(settings.near_plane)};
    planes_[1] = {k_.fx, 0.0, k_.cx + gu, 0.0};
    planes_[2] = {-k_.fx, 0.0, (w_ - 1) + gu - k_.cx, 0.0};
    planes_[3] = {0.0, k_.fy, k_.cy + gv, 0.0};
    planes_[4] = {0.0, -k_.fy, (h_ - 1) + gv - k_.cy, 0.0};
  }

  /// Draws one world-frame mesh with instance `id` and base colour `color`.
  void draw(const TriangleMesh& mesh, std::uint16_t id, Rgb color) {
    const Cloud cam = (r_ * mesh.vertices).colwise() + t_;
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
      draw_triangle(cam.col(mesh.faces(0, f)), cam.col(mesh.faces(1, f)), cam.col(mesh.faces(2, f)), id, color);
    }
  }

  /// Turns the inverse-depth buffer into depth.
  void finish() {
    for (float& d : frame_.depth.data) {
      if (d > 0.0f) d = 1.0f / d;
    }
  }

 private:
  using V3d = Eigen::Vector3d;

  template <class T>
  void reset(Image<T>& image, T value) {
    if (image.width == w_ && image.height == h_) {
      std::fill(image.data.begin(), image.data.end(), value);
    } else {
      image = Image<T>(w_, h_, value);
    }
  }

  void draw_triangle(const Vec3& a, const Vec3& b, const Vec3& c, std::uint16_t id, Rgb color) {
    const V3d pa = a.cast<double>(), pb = b.cast<double>(), pc = c.cast<double>();
    const V3d n = (pb - pa).cross(pc - pa);
    const double h = n.dot(pa);          // plane n . p = h; h < 0: the front side faces the camera
    if (!(std::abs(h) > 1e-18)) return;  // edge-on (plane through the camera centre) or degenerate
    if (settings_.cull_back_faces && h > 0.0) return;

    // Clip (only when some vertex is outside a plane).
    std::array<V3d, 9> poly{pa, pb, pc};
    int count = 3;
    bool inside = true;
    for (const auto& pl : planes_) {
      const double da = pl[0] * pa.x() + pl[1] * pa.y() + pl[2] * pa.z() + pl[3];
      const double db = pl[0] * pb.x() + pl[1] * pb.y() + pl[2] * pb.z() + pl[3];
      const double dc = pl[0] * pc.x() + pl[1] * pc.y() + pl[2] * pc.z() + pl[3];
      if (da < 0 && db < 0 && dc < 0) return;  // entirely outside this plane
      inside = inside && da >= 0 && db >= 0 && dc >= 0;
    }
    if (!inside) {
      for (const auto& pl : planes_) {  // Sutherland-Hodgman, the near plane first
        std::array<V3d, 9> next;
        int m = 0;
        for (int i = 0; i < count; ++i) {
          const V3d& p = poly[i];
          const V3d& q = poly[(i + 1) % count];
          const double dp = pl[0] * p.x() + pl[1] * p.y() + pl[2] * p.z() + pl[3];
          const double dq = pl[0] * q.x() + pl[1] * q.y() + pl[2] * q.z() + pl[3];
          if (dp >= 0) next[m++] = p;
          if ((dp >= 0) != (dq >= 0)) next[m++] = p + (dp / (dp - dq)) * (q - p);
        }
        count = m;
        poly = next;
        if (count < 3) return;
      }
    }

    // Exact inverse depth 1/z = A u + B v + C on the triangle's plane.
    const double A = n.x() / (k_.fx * h);
    const double B = n.y() / (k_.fy * h);
    const double C = (n.z() - n.x() * k_.cx / k_.fx - n.y() * k_.cy / k_.fy) / h;

    // Flat shading with the world-frame normal facing the camera.
    Vec3 normal_world = r_.transpose() * n.normalized().cast<float>();
    if (h > 0.0) normal_world = -normal_world;
    const float lambert = std::max(0.0f, normal_world.dot(light_));
    const float shade = settings_.ambient + (1.0f - settings_.ambient) * lambert;
    auto channel = [shade](std::uint8_t x) {
      return static_cast<std::uint8_t>(std::min(255.0f, std::round(shade * static_cast<float>(x))));
    };
    const Rgb shaded{channel(color.r), channel(color.g), channel(color.b)};

    std::array<std::array<std::int64_t, 2>, 9> s;  // snapped pixel coordinates, 1/kSub pixel
    for (int i = 0; i < count; ++i) {
      const double u = k_.fx * poly[i].x() / poly[i].z() + k_.cx;
      const double v = k_.fy * poly[i].y() / poly[i].z() + k_.cy;
      s[i] = {static_cast<std::int64_t>(std::llround(u * kSub)), static_cast<std::int64_t>(std::llround(v * kSub))};
    }
    for (int i = 1; i + 1 < count; ++i) fill(s[0], s[i], s[i + 1], A, B, C, id, shaded);
  }

  static constexpr std::int64_t kSub = 4096;  // sub-pixel steps (12 bits)

  void fill(std::array<std::int64_t, 2> p0, std::array<std::int64_t, 2> p1, std::array<std::int64_t, 2> p2, double A,
            double B, double C, std::uint16_t id, Rgb color) {
    std::int64_t area = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p1[1] - p0[1]) * (p2[0] - p0[0]);
    if (area == 0) return;
    if (area < 0) std::swap(p1, p2);
    // Pixel bounds (pixel centres at integer coordinates).
    auto ceil_div = [](std::int64_t x) { return x >= 0 ? (x + kSub - 1) / kSub : -((-x) / kSub); };
    auto floor_div = [](std::int64_t x) { return x >= 0 ? x / kSub : -((-x + kSub - 1) / kSub); };
    const std::int64_t x0 = std::max<std::int64_t>(0, ceil_div(std::min({p0[0], p1[0], p2[0]})));
    const std::int64_t x1 = std::min<std::int64_t>(w_ - 1, floor_div(std::max({p0[0], p1[0], p2[0]})));
    const std::int64_t y0 = std::max<std::int64_t>(0, ceil_div(std::min({p0[1], p1[1], p2[1]})));
    const std::int64_t y1 = std::min<std::int64_t>(h_ - 1, floor_div(std::max({p0[1], p1[1], p2[1]})));
    if (x0 > x1 || y0 > y1) return;

    // Edge function of edge a -> b at pixel (x, y): (bx - ax)(y - ay) - (by - ay)(x - ax) >= 0
    // inside; on the edge a pixel belongs to the triangle when the edge is a top or left edge.
    struct Edge {
      std::int64_t row;   // value at (x0, y)
      std::int64_t dx;    // change per pixel in x
      std::int64_t dy;    // change per pixel in y
      std::int64_t bias;  // 0 for top-left edges, -1 otherwise
    };
    auto make_edge = [&](const std::array<std::int64_t, 2>& a, const std::array<std::int64_t, 2>& b) {
      const std::int64_t ex = b[0] - a[0], ey = b[1] - a[1];
      Edge e;
      e.row = ex * (y0 * kSub - a[1]) - ey * (x0 * kSub - a[0]);
      e.dx = -ey * kSub;
      e.dy = ex * kSub;
      e.bias = (ey < 0 || (ey == 0 && ex > 0)) ? 0 : -1;
      return e;
    };
    std::array<Edge, 3> edges{make_edge(p0, p1), make_edge(p1, p2), make_edge(p2, p0)};
    float* inv_depth = frame_.depth.data.data();
    for (std::int64_t y = y0; y <= y1; ++y) {
      std::int64_t e0 = edges[0].row + edges[0].bias, e1 = edges[1].row + edges[1].bias,
                   e2 = edges[2].row + edges[2].bias;
      const double row_inv = B * static_cast<double>(y) + C;
      const std::size_t row_index = static_cast<std::size_t>(y) * static_cast<std::size_t>(w_);
      for (std::int64_t x = x0; x <= x1; ++x) {
        if ((e0 | e1 | e2) >= 0) {
          const float inv = static_cast<float>(row_inv + A * static_cast<double>(x));
          const std::size_t i = row_index + static_cast<std::size_t>(x);
          if (inv > inv_depth[i]) {
            inv_depth[i] = inv;
            frame_.mask.data[i] = id;
            frame_.color.data[i] = color;
          }
        }
        e0 += edges[0].dx;
        e1 += edges[1].dx;
        e2 += edges[2].dx;
      }
      for (auto& e : edges) e.row += e.dy;
    }
  }

  CameraIntrinsics k_;
  RenderSettings settings_;
  int w_, h_;
  Mat3 r_;
  Vec3 t_;
  Vec3 light_;
  std::array<std::array<double, 4>, 5> planes_{};
  RenderedFrame& frame_;
};

}  // namespace detail
#endif  // CLUTTEREST_DEFINE

/// Renders the world-frame meshes (mesh k gets instance id k + 1 and colour colors[k], or
/// instance_color(k) when `colors` is empty) and, when settings.render_table, the table square
/// at z = 0 (id 0). Throws clutterest::Error on invalid camera, meshes, colours or settings.
/// `frame` is overwritten; its buffers are reused when it already has the camera's size (no
/// allocation per frame in a camera loop).
CLUTTEREST_INLINE void render_into(RenderedFrame& frame, const Camera& camera,
                                   const std::vector<TriangleMesh>& world_meshes, const std::vector<Rgb>& colors = {},
                                   const RenderSettings& settings = {})
#if CLUTTEREST_DEFINE
{
  camera.validate();
  CLUTTEREST_CHECK(colors.empty() || colors.size() == world_meshes.size(),
                   "render: got " + std::to_string(colors.size()) + " colours for " +
                       std::to_string(world_meshes.size()) + " meshes (give none or one per mesh)");
  CLUTTEREST_CHECK(camera.intrinsics.width <= 16384 && camera.intrinsics.height <= 16384,
                   "render: images are at most 16384 pixels wide and high (integer edge functions)");
  CLUTTEREST_CHECK(world_meshes.size() < 65535, "render: at most 65534 meshes (uint16 instance ids)");
  CLUTTEREST_CHECK(std::isfinite(settings.near_plane) && settings.near_plane > 0.0f,
                   "render: near_plane must be positive and finite");
  CLUTTEREST_CHECK(std::isfinite(settings.table_half_extent) && settings.table_half_extent > 0.0f,
                   "render: table_half_extent must be positive and finite");
  CLUTTEREST_CHECK(settings.light_dir.allFinite() && settings.light_dir.norm() > 0.0f,
                   "render: light_dir must be a finite non-zero vector");
  CLUTTEREST_CHECK(settings.ambient >= 0.0f && settings.ambient <= 1.0f, "render: ambient must be in [0, 1]");
  for (std::size_t k = 0; k < world_meshes.size(); ++k) {
    if (!world_meshes[k].empty()) check_mesh(world_meshes[k], "render: mesh " + std::to_string(k));
  }
  detail::FrameRasterizer raster(camera, settings, frame);
  for (std::size_t k = 0; k < world_meshes.size(); ++k) {
    if (world_meshes[k].empty()) continue;
    raster.draw(world_meshes[k], static_cast<std::uint16_t>(k + 1), colors.empty() ? instance_color(k) : colors[k]);
  }
  if (settings.render_table) {
    const float e = settings.table_half_extent;
    TriangleMesh table;
    table.vertices.resize(3, 4);
    table.vertices << -e, e, e, -e,  //
        -e, -e, e, e,                //
        0, 0, 0, 0;
    table.faces.resize(3, 2);
    table.faces << 0, 0,  //
        1, 2,             //
        2, 3;
    raster.draw(table, 0, settings.table_color);
  }
  raster.finish();
}
#else
    ;
#endif

/// As render_into(), into a new frame.
inline RenderedFrame render(const Camera& camera, const std::vector<TriangleMesh>& world_meshes,
                            const std::vector<Rgb>& colors = {}, const RenderSettings& settings = {}) {
  RenderedFrame frame;
  render_into(frame, camera, world_meshes, colors, settings);
  return frame;
}

/// Adds N(0, sigma^2) noise (clutterest::Rng, seeded) to every pixel with depth > 0; results
/// stay positive (clamped at 1e-6 m).
inline void add_depth_noise(DepthImage& depth, float sigma, std::uint64_t seed) {
  CLUTTEREST_CHECK(std::isfinite(sigma) && sigma >= 0.0f,
                   "add_depth_noise: sigma must be finite and >= 0, got " + std::to_string(sigma));
  Rng rng(seed);
  for (float& d : depth.data) {
    if (d > 0.0f) d = std::max(1e-6f, d + static_cast<float>(sigma * rng.normal()));
  }
}

}  // namespace clutterest
