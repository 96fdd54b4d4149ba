#pragma once
// Drawing helpers for the PNG figures: a perceptual colormap, instance colours, lines, discs and
// arrows on ColorImage, and renderings of the maps (height, instance, uncertainty + push arrow)
// in the style of the paper's Fig. 4 and Fig. 10.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "clutterest/core/image.hpp"
#include "clutterest/interaction/push.hpp"
#include "clutterest/uncertainty/map.hpp"

namespace clutterest_app {

using clutterest::ColorImage;
using clutterest::Image;
using clutterest::Rgb;

/// Viridis-like colormap (piecewise-linear through 9 samples of viridis), t in [0, 1].
inline Rgb colormap(float t) {
  static constexpr std::array<std::array<float, 3>, 9> k = {{{68, 1, 84},
                                                             {71, 44, 122},
                                                             {59, 81, 139},
                                                             {44, 113, 142},
                                                             {33, 144, 141},
                                                             {39, 173, 129},
                                                             {92, 200, 99},
                                                             {170, 220, 50},
                                                             {253, 231, 37}}};
  if (!std::isfinite(t)) t = 0.0f;
  t = std::clamp(t, 0.0f, 1.0f) * 8.0f;
  const int i = std::min(7, static_cast<int>(t));
  const float f = t - static_cast<float>(i);
  Rgb c;
  c.r = static_cast<std::uint8_t>(std::lround(k[i][0] + f * (k[i + 1][0] - k[i][0])));
  c.g = static_cast<std::uint8_t>(std::lround(k[i][1] + f * (k[i + 1][1] - k[i][1])));
  c.b = static_cast<std::uint8_t>(std::lround(k[i][2] + f * (k[i + 1][2] - k[i][2])));
  return c;
}

/// A distinct colour per instance id (golden-angle hue walk); id 0 is dark grey.
inline Rgb instance_color(std::uint16_t id) {
  if (id == 0) return {40, 40, 40};
  const float h = std::fmod(static_cast<float>(id) * 137.508f, 360.0f) / 60.0f;
  const float s = 0.75f, v = 0.95f;
  const float c = v * s, x = c * (1.0f - std::abs(std::fmod(h, 2.0f) - 1.0f)), m = v - c;
  float r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  return {static_cast<std::uint8_t>(std::lround(255 * (r + m))), static_cast<std::uint8_t>(std::lround(255 * (g + m))),
          static_cast<std::uint8_t>(std::lround(255 * (b + m)))};
}

/// Maps [lo, hi] through the colormap; NaN pixels get `missing`.
inline ColorImage colorize(const Image<float>& img, float lo, float hi, Rgb missing = {0, 0, 0}) {
  ColorImage out(img.width, img.height);
  const float span = hi > lo ? hi - lo : 1.0f;
  for (std::size_t i = 0; i < img.data.size(); ++i) {
    const float x = img.data[i];
    out.data[i] = std::isnan(x) ? missing : colormap((x - lo) / span);
  }
  return out;
}

inline void set_pixel(ColorImage& img, int u, int v, Rgb c) {
  if (img.contains(u, v)) img(u, v) = c;
}

/// Filled disc of `radius` pixels at (x, y).
inline void draw_disc(ColorImage& img, float x, float y, float radius, Rgb c) {
  const int r = static_cast<int>(std::ceil(radius));
  const int cu = static_cast<int>(std::lround(x)), cv = static_cast<int>(std::lround(y));
  for (int v = cv - r; v <= cv + r; ++v) {
    for (int u = cu - r; u <= cu + r; ++u) {
      const float dx = static_cast<float>(u) - x, dy = static_cast<float>(v) - y;
      if (dx * dx + dy * dy <= radius * radius) set_pixel(img, u, v, c);
    }
  }
}

/// Line from (x0, y0) to (x1, y1) (pixel coordinates) of the given thickness.
inline void draw_line(ColorImage& img, float x0, float y0, float x1, float y1, Rgb c, float thickness = 1.0f) {
  const float len = std::hypot(x1 - x0, y1 - y0);
  const int n = std::max(1, static_cast<int>(std::ceil(len * 2.0f)));
  for (int i = 0; i <= n; ++i) {
    const float t = static_cast<float>(i) / static_cast<float>(n);
    const float x = x0 + t * (x1 - x0), y = y0 + t * (y1 - y0);
    if (thickness <= 1.0f)
      set_pixel(img, static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)), c);
    else
      draw_disc(img, x, y, 0.5f * thickness, c);
  }
}

/// Arrow from (x0, y0) to (x1, y1) with a head of `head` pixels.
inline void draw_arrow(ColorImage& img, float x0, float y0, float x1, float y1, Rgb c, float thickness = 3.0f,
                       float head = 14.0f) {
  draw_line(img, x0, y0, x1, y1, c, thickness);
  const float len = std::hypot(x1 - x0, y1 - y0);
  if (len < 1e-3f) return;
  const float ux = (x1 - x0) / len, uy = (y1 - y0) / len;
  const float ca = std::cos(0.45f), sa = std::sin(0.45f);
  for (float s : {1.0f, -1.0f}) {
    const float bx = -(ux * ca - s * uy * sa), by = -(s * ux * sa + uy * ca);
    draw_line(img, x1, y1, x1 + head * bx, y1 + head * by, c, thickness);
  }
}

/// The observed height map, [0, max_height] through the colormap; unobserved pixels black.
inline ColorImage render_height_map(const clutterest::HeightMap& m, float max_height = 0.25f) {
  return colorize(m.height, 0.0f, max_height, {0, 0, 0});
}

/// The observed instance map, one colour per label.
inline ColorImage render_instance_map(const Image<std::uint16_t>& labels) {
  ColorImage out(labels.width, labels.height);
  for (std::size_t i = 0; i < labels.data.size(); ++i) out.data[i] = instance_color(labels.data[i]);
  return out;
}

/// Pixel coordinates (continuous, pixel centres at integers) of world x-y on the map grid.
inline std::array<float, 2> map_pixel(const clutterest::MapGrid& g, float x, float y) {
  return {(x - g.x_min) / g.resolution - 0.5f, (g.y_max - y) / g.resolution - 0.5f};
}

/// Draws a push (arrow start -> end, dot at the start) onto an image of the map grid.
inline void draw_push(ColorImage& img, const clutterest::MapGrid& g, const clutterest::Push& p,
                      Rgb color = {230, 30, 30}) {
  const auto a = map_pixel(g, p.start.x(), p.start.y());
  const clutterest::Vec3 e = p.end();
  const auto b = map_pixel(g, e.x(), e.y());
  draw_arrow(img, a[0], a[1], b[0], b[1], color, 3.0f, 14.0f);
  draw_disc(img, a[0], a[1], 4.0f, {255, 255, 255});
}

/// The uncertainty map in [0, 1] through the colormap (no object: dark), with an optional push
/// drawn as a red arrow from its start to its end and a white dot at the start.
inline ColorImage render_uncertainty_map(const clutterest::UncertaintyMap& m, const clutterest::Push* push = nullptr) {
  ColorImage out(m.uncertainty.width, m.uncertainty.height);
  for (std::size_t i = 0; i < m.uncertainty.data.size(); ++i) {
    out.data[i] = m.owner.data[i] == 0 ? Rgb{20, 20, 20} : colormap(m.uncertainty.data[i]);
  }
  if (push) draw_push(out, m.grid, *push);
  return out;
}

}  // namespace clutterest_app
