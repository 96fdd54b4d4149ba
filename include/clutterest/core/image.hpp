#pragma once
// A minimal row-major image container shared by sensing, maps and PNG output.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"

namespace clutterest {

/// Row-major image of `T`, pixel (u, v) = column u, row v; data[v * width + u].
template <class T>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<T> data;

  Image() = default;
  Image(int w, int h, T fill = T{}) : width(w), height(h) {
    CLUTTEREST_CHECK(w >= 0 && h >= 0,
                     "image size must be non-negative, got " + std::to_string(w) + " x " + std::to_string(h));
    data.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), fill);
  }

  bool empty() const { return data.empty(); }
  bool contains(int u, int v) const { return u >= 0 && v >= 0 && u < width && v < height; }
  T& operator()(int u, int v) { return data[static_cast<std::size_t>(v) * width + u]; }
  const T& operator()(int u, int v) const { return data[static_cast<std::size_t>(v) * width + u]; }
};

/// Depth in metres along the camera axis; 0 where nothing was hit.
using DepthImage = Image<float>;
/// Instance ids; 0 is background (table), objects are 1..N.
using InstanceMask = Image<std::uint16_t>;

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};
using ColorImage = Image<Rgb>;

}  // namespace clutterest
