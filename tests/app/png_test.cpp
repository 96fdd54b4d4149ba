#include "clutterest_app/png.hpp"

#include "clutterest_app/atomic_file.hpp"

#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <filesystem>

using namespace clutterest;
using namespace clutterest_app;

namespace {
std::string out_dir() {
  const std::string d = (std::filesystem::path(CLUTTEREST_BINARY_DIR) / "test_out" / "app").string();
  std::filesystem::create_directories(d);
  return d;
}
}  // namespace

TEST_CASE("16-bit grey PNG round trip keeps every value", "[map]") {
  Image<std::uint16_t> img(37, 11);
  for (int v = 0; v < img.height; ++v) {
    for (int u = 0; u < img.width; ++u) img(u, v) = static_cast<std::uint16_t>(u * 1771 + v * 5003 + (u * v) % 7);
  }
  img(0, 0) = 0;
  img(1, 0) = 65535;
  img(2, 0) = 256;
  const std::string path = out_dir() + "/gray16.png";
  write_png_gray16(path, img);
  const GrayPng back = read_png_gray(path);
  CHECK(back.bits == 16);
  CHECK(back.channels == 1);
  REQUIRE(back.image.width == 37);
  REQUIRE(back.image.height == 11);
  CHECK(back.image.data == img.data);
  // No temporary left behind.
  for (const auto& e : std::filesystem::directory_iterator(out_dir())) {
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
  }
}

TEST_CASE("RGB PNG round trip, 8-bit grey is read as raw values", "[map]") {
  ColorImage c(5, 3);
  for (std::size_t i = 0; i < c.data.size(); ++i) {
    c.data[i] = Rgb{static_cast<std::uint8_t>(i * 10), static_cast<std::uint8_t>(255 - i), 7};
  }
  const std::string path = out_dir() + "/rgb.png";
  write_png_rgb(path, c);
  const ColorImage back = read_png_rgb(path);
  REQUIRE(back.width == 5);
  for (std::size_t i = 0; i < c.data.size(); ++i) {
    CHECK(back.data[i].r == c.data[i].r);
    CHECK(back.data[i].g == c.data[i].g);
    CHECK(back.data[i].b == c.data[i].b);
  }
  // An 8-bit grey mask with ids 0..3 stays 0..3 (not scaled to 16 bits).
  Image<std::uint8_t> ids(3, 2, 0);
  ids.data = {0, 1, 2, 3, 2, 1};
  const std::string mpath = out_dir() + "/mask8.png";
  write_png_gray8(mpath, ids);
  const GrayPng m = read_png_gray(mpath);
  CHECK(m.bits == 8);
  CHECK(m.image(2, 0) == 2);
  CHECK(m.image(0, 1) == 3);
  // The first channel of a colour file.
  const GrayPng first = read_png_gray(path);
  CHECK(first.channels == 3);
  CHECK(first.image(1, 0) == 10);
}

TEST_CASE("PNG errors name the file", "[map]") {
  CHECK_THROWS_WITH(read_png_gray("/nonexistent/x.png"), Catch::Contains("/nonexistent/x.png"));
  CHECK_THROWS_AS(write_png_rgb(out_dir() + "/e.png", ColorImage()), Error);
  CHECK_THROWS_WITH(write_png_rgb("/nonexistent/dir/e.png", ColorImage(2, 2)), Catch::Contains("does not exist"));
  const std::string txt = out_dir() + "/not_a_png.png";
  write_text_atomic(txt, "hello");
  CHECK_THROWS_AS(read_png_gray(txt), Error);
}
