#pragma once
// PNG input and output for programs (Debian's stb, compiled once in src/png.cpp):
//   write_png_rgb      8-bit RGB (stb_image_write)
//   write_png_gray8    8-bit grey (stb_image_write)
//   write_png_gray16   16-bit grey (our own chunk writer around stb's zlib compressor; stb
//                      writes only 8-bit PNGs) - depth in millimetres, instance masks
//   read_png_gray      8- or 16-bit grey (or the first channel of colour), raw values
//   read_png_rgb       8-bit RGB
// All writes are atomic (atomic_file.hpp). Errors throw clutterest::Error with the file name.

#include <cstdint>
#include <string>

#include "clutterest/core/image.hpp"

namespace clutterest_app {

/// Writes an 8-bit RGB PNG.
void write_png_rgb(const std::string& path, const clutterest::ColorImage& img);

/// Writes an 8-bit greyscale PNG (e.g. an instance mask with at most 255 ids).
void write_png_gray8(const std::string& path, const clutterest::Image<std::uint8_t>& img);

/// Writes a 16-bit greyscale PNG (values stored as they are, big-endian as PNG requires).
void write_png_gray16(const std::string& path, const clutterest::Image<std::uint16_t>& img);

struct GrayPng {
  clutterest::Image<std::uint16_t> image;  ///< raw sample values (8-bit files are widened, not scaled)
  int bits = 8;                            ///< 8 or 16
  int channels = 1;                        ///< channels in the file (only the first is returned)
};

/// Reads a PNG as greyscale raw values: 16-bit files as they are, 8-bit files widened (value
/// 7 stays 7). Colour files give their first channel. Throws with the file name on failure.
GrayPng read_png_gray(const std::string& path);

/// Reads an 8-bit RGB PNG (grey files are expanded).
clutterest::ColorImage read_png_rgb(const std::string& path);

}  // namespace clutterest_app
