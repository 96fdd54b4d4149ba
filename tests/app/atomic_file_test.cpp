#include "clutterest_app/atomic_file.hpp"

#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace clutterest_app;

TEST_CASE("atomic writes replace the file or leave the old one intact", "[map]") {
  const std::string dir = std::string(CLUTTEREST_BINARY_DIR) + "/test_out/atomic";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/a.txt";
  write_text_atomic(path, "first");
  auto read = [&] {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  CHECK(read() == "first");
  // A writer that fails half-way: the old content stays, no temporary remains.
  CHECK_THROWS(write_atomic(path, [](const std::string& tmp) {
    std::ofstream(tmp) << "half";
    throw std::runtime_error("disk full");
  }));
  CHECK(read() == "first");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  CHECK(files == 1);
  // A writer that writes nothing is an error.
  CHECK_THROWS_AS(write_atomic(path, [](const std::string&) {}), clutterest::Error);
  write_text_atomic(path, "second");
  CHECK(read() == "second");
}
