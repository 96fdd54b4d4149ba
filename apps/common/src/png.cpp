// PNG reading and writing through Debian's stb (declared in clutterest_app/png.hpp). stb's
// implementation is compiled here only; its own warnings are silenced for this file by
// apps/common/CMakeLists.txt.
#include "clutterest_app/png.hpp"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest_app/atomic_file.hpp"

#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb/stb_image.h>

namespace clutterest_app {

using clutterest::ColorImage;
using clutterest::Image;
using clutterest::Rgb;

namespace {
std::uint32_t crc32(const unsigned char* data, std::size_t n, std::uint32_t crc = 0) {
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}
void put_u32(std::vector<unsigned char>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<unsigned char>(v >> s));
}
void put_chunk(std::vector<unsigned char>& out, const char* type, const unsigned char* data, std::size_t n) {
  put_u32(out, static_cast<std::uint32_t>(n));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  if (n) out.insert(out.end(), data, data + n);
  put_u32(out, crc32(out.data() + start, n + 4));
}
}  // namespace

/// Writes an 8-bit RGB PNG.
void write_png_rgb(const std::string& path, const ColorImage& img) {
  CLUTTEREST_CHECK(img.width > 0 && img.height > 0, "write_png_rgb: empty image for '" + path + "'");
  static_assert(sizeof(Rgb) == 3, "Rgb must be 3 packed bytes");
  write_atomic(path, [&](const std::string& tmp) {
    const int ok = stbi_write_png(tmp.c_str(), img.width, img.height, 3, img.data.data(), img.width * 3);
    CLUTTEREST_CHECK(ok != 0, "cannot write PNG '" + path + "'");
  });
}

void write_png_gray8(const std::string& path, const Image<std::uint8_t>& img) {
  CLUTTEREST_CHECK(img.width > 0 && img.height > 0, "write_png_gray8: empty image for '" + path + "'");
  write_atomic(path, [&](const std::string& tmp) {
    const int ok = stbi_write_png(tmp.c_str(), img.width, img.height, 1, img.data.data(), img.width);
    CLUTTEREST_CHECK(ok != 0, "cannot write PNG '" + path + "'");
  });
}

/// Writes a 16-bit greyscale PNG (values stored as they are, big-endian as PNG requires).
void write_png_gray16(const std::string& path, const Image<std::uint16_t>& img) {
  CLUTTEREST_CHECK(img.width > 0 && img.height > 0, "write_png_gray16: empty image for '" + path + "'");
  const std::size_t row = 1 + 2 * static_cast<std::size_t>(img.width);
  std::vector<unsigned char> raw(row * static_cast<std::size_t>(img.height));
  for (int v = 0; v < img.height; ++v) {
    unsigned char* r = raw.data() + row * static_cast<std::size_t>(v);
    r[0] = 0;  // filter: none
    for (int u = 0; u < img.width; ++u) {
      const std::uint16_t x = img(u, v);
      r[1 + 2 * u] = static_cast<unsigned char>(x >> 8);
      r[2 + 2 * u] = static_cast<unsigned char>(x & 0xFF);
    }
  }
  int zlen = 0;
  unsigned char* z = stbi_zlib_compress(raw.data(), static_cast<int>(raw.size()), &zlen, 8);
  CLUTTEREST_CHECK(z != nullptr, "write_png_gray16: compression failed for '" + path + "'");
  std::unique_ptr<unsigned char, void (*)(void*)> zhold(z, std::free);
  std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<unsigned char> ihdr;
  put_u32(ihdr, static_cast<std::uint32_t>(img.width));
  put_u32(ihdr, static_cast<std::uint32_t>(img.height));
  ihdr.insert(ihdr.end(), {16, 0, 0, 0, 0});  // bit depth 16, grey, deflate, adaptive, no interlace
  put_chunk(png, "IHDR", ihdr.data(), ihdr.size());
  put_chunk(png, "IDAT", z, static_cast<std::size_t>(zlen));
  put_chunk(png, "IEND", nullptr, 0);
  write_atomic(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    CLUTTEREST_CHECK(out.good(), "cannot open '" + tmp + "' for writing");
    out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    CLUTTEREST_CHECK(out.good(), "writing '" + path + "' failed");
  });
}

/// Reads a PNG as greyscale raw values: 16-bit files as they are, 8-bit files widened (value
/// 7 stays 7). Colour files give their first channel. Throws with the file name on failure.
GrayPng read_png_gray(const std::string& path) {
  int w = 0, h = 0, n = 0;
  CLUTTEREST_CHECK(
      stbi_info(path.c_str(), &w, &h, &n) != 0,
      "cannot read PNG '" + path + "': " + (stbi_failure_reason() ? stbi_failure_reason() : "unknown error"));
  GrayPng out;
  out.channels = n;
  out.bits = stbi_is_16_bit(path.c_str()) ? 16 : 8;
  out.image = Image<std::uint16_t>(w, h, 0);
  const std::size_t count = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (out.bits == 16) {
    std::uint16_t* d = stbi_load_16(path.c_str(), &w, &h, &n, 0);
    CLUTTEREST_CHECK(d != nullptr, "cannot decode PNG '" + path + "'");
    for (std::size_t i = 0; i < count; ++i) out.image.data[i] = d[i * static_cast<std::size_t>(n)];
    stbi_image_free(d);
  } else {
    unsigned char* d = stbi_load(path.c_str(), &w, &h, &n, 0);
    CLUTTEREST_CHECK(d != nullptr, "cannot decode PNG '" + path + "'");
    for (std::size_t i = 0; i < count; ++i) out.image.data[i] = d[i * static_cast<std::size_t>(n)];
    stbi_image_free(d);
  }
  return out;
}

/// Reads an 8-bit RGB PNG (grey files are expanded).
ColorImage read_png_rgb(const std::string& path) {
  int w = 0, h = 0, n = 0;
  unsigned char* d = stbi_load(path.c_str(), &w, &h, &n, 3);
  CLUTTEREST_CHECK(d != nullptr, "cannot read PNG '" + path +
                                     "': " + (stbi_failure_reason() ? stbi_failure_reason() : "unknown error"));
  ColorImage img(w, h);
  std::memcpy(img.data.data(), d, static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
  stbi_image_free(d);
  return img;
}

}  // namespace clutterest_app
