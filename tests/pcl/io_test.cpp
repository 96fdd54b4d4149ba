#include "clutterest/pcl/io.hpp"

#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "clutterest/core/random.hpp"

using namespace clutterest;

namespace {
// A fresh file path per test (test cases may run in parallel under ctest -j).
std::string temp_path(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(CLUTTEREST_BINARY_DIR) / "test_output" / "pcl_io";
  std::filesystem::create_directories(dir);
  const std::filesystem::path p = dir / name;
  std::filesystem::remove(p);
  return p.string();
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

Cloud random_cloud(Eigen::Index n, std::uint64_t seed) {
  Rng rng(seed);
  Cloud c(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) c(d, i) = static_cast<float>(rng.uniform(-1.0, 1.0));
  }
  return c;
}

// The error message of f(), or "" if it did not throw clutterest::Error.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("pcl io: PLY and PCD round trips are exact", "[pcl][io]") {
  const Cloud c = random_cloud(1000, 1);
  for (FileEncoding enc : {FileEncoding::binary, FileEncoding::ascii}) {
    const std::string tag = enc == FileEncoding::binary ? "bin" : "ascii";
    const std::string ply = temp_path("round_trip_" + tag + ".ply");
    write_ply(ply, c, enc);
    CHECK(read_ply(ply) == c);
    CHECK(read_cloud(ply) == c);
    const std::string pcd = temp_path("round_trip_" + tag + ".PCD");
    write_pcd(pcd, c, enc);
    CHECK(read_pcd(pcd) == c);
    CHECK(read_cloud(pcd) == c);
  }
}

TEST_CASE("pcl io: PLY with a per-point scalar field round trips", "[pcl][io]") {
  const Cloud c = random_cloud(500, 2);
  Scalars u(500);
  for (Eigen::Index i = 0; i < 500; ++i) u[i] = static_cast<float>(i) / 499.0f;
  for (FileEncoding enc : {FileEncoding::binary, FileEncoding::ascii}) {
    const std::string path =
        temp_path(std::string("scalars_") + (enc == FileEncoding::binary ? "bin" : "ascii") + ".ply");
    write_ply_with_scalars(path, c, u, "uncertainty", enc);
    const CloudWithScalars back = read_ply_with_scalars(path, "uncertainty");
    CHECK(back.points == c);
    CHECK(back.values == u);
    CHECK(read_ply(path) == c);  // the plain reader ignores the extra property
    CHECK(read_bytes(path).find("property float uncertainty") != std::string::npos);
    // Asking for another field names it.
    CHECK_THAT(error_of([&] { read_ply_with_scalars(path, "confidence"); }),
               Catch::Contains("no field 'confidence'") && Catch::Contains(path));
  }
}

TEST_CASE("pcl io: PLY written by other tools (double and int properties, faces)", "[pcl][io]") {
  const std::string path = temp_path("foreign.ply");
  write_text(path,
             "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 3\n"
             "property double x\nproperty double y\nproperty double z\nproperty uchar red\n"
             "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
             "0.5 1.5 -2.25 255\n1 2 3 0\n-1 0 0.125 7\n3 0 1 2\n");
  const Cloud c = read_ply(path);
  REQUIRE(c.cols() == 3);
  CHECK(c.col(0) == Vec3(0.5f, 1.5f, -2.25f));
  CHECK(c.col(2) == Vec3(-1.0f, 0.0f, 0.125f));
}

TEST_CASE("pcl io: missing, empty and garbage files throw clutterest::Error naming the file", "[pcl][io]") {
  const std::string missing = temp_path("missing.ply");
  CHECK_THAT(error_of([&] { read_ply(missing); }), Catch::Contains(missing) && Catch::Contains("no such file"));
  CHECK_THAT(error_of([&] { read_pcd(temp_path("missing.pcd")); }), Catch::Contains("no such file"));

  const std::string empty_ply = temp_path("empty.ply"), empty_pcd = temp_path("empty.pcd");
  write_text(empty_ply, "");
  write_text(empty_pcd, "");
  CHECK_THAT(error_of([&] { read_ply(empty_ply); }), Catch::Contains(empty_ply) && Catch::Contains("empty file"));
  CHECK_THAT(error_of([&] { read_pcd(empty_pcd); }), Catch::Contains("empty file"));

  std::string noise(4096, '\0');
  Rng rng(3);
  for (char& ch : noise) ch = static_cast<char>(rng.below(256));
  for (const std::string& bytes : {noise, std::string("hello world\n"), std::string("ply\n")}) {
    const std::string ply = temp_path("garbage.ply"), pcd = temp_path("garbage.pcd");
    write_text(ply, bytes);
    write_text(pcd, bytes);
    CHECK_THAT(error_of([&] { read_ply(ply); }), Catch::Contains(ply));
    CHECK_THAT(error_of([&] { read_pcd(pcd); }), Catch::Contains(pcd));
  }
  CHECK_THAT(error_of([&] { read_cloud(temp_path("cloud.xyz")); }), Catch::Contains("unknown extension"));
}

TEST_CASE("pcl io: truncated files throw clutterest::Error", "[pcl][io]") {
  const Cloud c = random_cloud(200, 4);
  for (FileEncoding enc : {FileEncoding::binary, FileEncoding::ascii}) {
    const std::string tag = enc == FileEncoding::binary ? "bin" : "ascii";
    const std::string ply = temp_path("full_" + tag + ".ply");
    const std::string pcd = temp_path("full_" + tag + ".pcd");
    write_ply(ply, c, enc);
    write_pcd(pcd, c, enc);
    for (const std::string& full : {ply, pcd}) {
      const std::string bytes = read_bytes(full);
      const std::size_t header_end = bytes.find(full == ply ? "end_header\n" : "DATA");
      REQUIRE(header_end != std::string::npos);
      const std::size_t data_start = bytes.find('\n', header_end) + 1;
      // PCL pads binary PCD files beyond the data: cut within the 200 x 12 bytes of points.
      const std::size_t data_size = std::min<std::size_t>(bytes.size() - data_start, 2400);
      // Cut in the header, just after it, and in the middle of the data.
      for (std::size_t cut : {header_end / 2, data_start + 5, data_start + data_size / 2}) {
        const std::string t = temp_path("cut_" + tag + (full == ply ? ".ply" : ".pcd"));
        write_text(t, bytes.substr(0, cut));
        INFO(t << " cut at " << cut << " of " << bytes.size());
        CHECK_THAT(error_of([&] { read_cloud(t); }), Catch::Contains(t));
      }
    }
  }
}

TEST_CASE("pcl io: NaN points, no points, no z throw clutterest::Error", "[pcl][io]") {
  const std::string nan_ply = temp_path("nan.ply");
  write_text(nan_ply,
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
             "property float z\nend_header\n0 0 0\n1 nan 1\n2 2 2\n");
  CHECK_THAT(error_of([&] { read_ply(nan_ply); }),
             Catch::Contains(nan_ply) && Catch::Contains("NaN") && Catch::Contains("point 1"));
  const std::string nan_pcd = temp_path("nan.pcd");
  write_text(nan_pcd,
             "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
             "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0 0 0\nnan nan nan\n");
  CHECK_THAT(error_of([&] { read_pcd(nan_pcd); }), Catch::Contains("NaN"));
  const std::string none = temp_path("none.ply");
  write_text(none,
             "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
             "property float z\nend_header\n");
  CHECK_THAT(error_of([&] { read_ply(none); }), Catch::Contains(none));
  const std::string flat = temp_path("flat.ply");
  write_text(flat,
             "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
             "end_header\n0 0\n1 1\n");
  CHECK_THAT(error_of([&] { read_ply(flat); }), Catch::Contains("no field 'z'"));
}

TEST_CASE("pcl io: writing validates its input", "[pcl][io]") {
  const Cloud c = random_cloud(10, 5);
  Cloud nan = c;
  nan(0, 3) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(write_ply(temp_path("w.ply"), nan), Error);
  CHECK_THROWS_AS(write_pcd(temp_path("w.pcd"), Cloud(3, 0)), Error);
  CHECK_THROWS_AS(write_ply_with_scalars(temp_path("w.ply"), c, Scalars::Zero(9)), Error);
  CHECK_THROWS_AS(write_ply_with_scalars(temp_path("w.ply"), c, Scalars::Zero(10), "x"), Error);
  CHECK_THROWS_AS(write_ply_with_scalars(temp_path("w.ply"), c, Scalars::Zero(10), "a b"), Error);
  CHECK_THROWS_AS(write_ply(temp_path("no_such_dir/w.ply"), c), Error);
  CHECK_THROWS_AS(write_pcd(temp_path("no_such_dir/w.pcd"), c), Error);
}
