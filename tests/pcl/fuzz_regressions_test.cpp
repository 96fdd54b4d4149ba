// Replays the seed corpus and every input that once crashed a fuzz target (fuzz/regressions).
#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "../../fuzz/fuzz_targets_pcl.hpp"

namespace fs = std::filesystem;

namespace {
std::vector<std::uint8_t> bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST_CASE("cloud readers: seed corpus parses to the known clouds", "[reliability][fuzz]") {
  const fs::path dir = fs::path(CLUTTEREST_SOURCE_DIR) / "fuzz/corpus/cloud_io";
  CHECK(clutterest::read_cloud((dir / "ascii.ply").string()).cols() == 3);
  CHECK(clutterest::read_cloud((dir / "ascii.pcd").string()).cols() == 2);
  const auto b = clutterest::read_cloud((dir / "binary.pcd").string());
  REQUIRE(b.cols() == 2);
  CHECK(b(2, 1) == 3.0f);
}

TEST_CASE("cloud readers: every recorded fuzz input is accepted or rejected cleanly", "[reliability][fuzz]") {
  int replayed = 0;
  for (const char* sub : {"fuzz/corpus/cloud_io", "fuzz/regressions/cloud_io"}) {
    const fs::path dir = fs::path(CLUTTEREST_SOURCE_DIR) / sub;
    if (!fs::exists(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const auto data = bytes_of(entry.path());
      INFO(entry.path().string());
      CHECK(clutterest::fuzz::cloud_readers(data.data(), data.size()) == 0);
      ++replayed;
    }
  }
  CHECK(replayed >= 4);
}

TEST_CASE("cloud readers: truncated copies of valid files never crash", "[reliability][fuzz]") {
  const fs::path dir = fs::path(CLUTTEREST_SOURCE_DIR) / "fuzz/corpus/cloud_io";
  for (const char* name : {"ascii.ply", "binary.ply", "ascii.pcd", "binary.pcd"}) {
    const auto data = bytes_of(dir / name);
    REQUIRE(data.size() > 10);
    for (std::size_t n = 0; n < data.size(); n += 3) {
      CHECK(clutterest::fuzz::cloud_readers(data.data(), n) == 0);
    }
  }
}
