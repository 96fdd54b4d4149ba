// Replays the model-file seed corpus and every input that once crashed its fuzz target.
#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "../../fuzz/fuzz_targets_core.hpp"

namespace fs = std::filesystem;

namespace {
std::vector<std::uint8_t> bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST_CASE("model file: the seed corpus parses to its network", "[reliability][fuzz]") {
  const auto raw = bytes_of(fs::path(CLUTTEREST_SOURCE_DIR) / "fuzz/corpus/model_file/raw_small.bin");
  REQUIRE(raw.size() > 1);
  const auto m = clutterest::nn::parse_model(std::vector<std::uint8_t>(raw.begin() + 1, raw.end()));
  REQUIRE(m.networks.size() == 1);
  CHECK(m.meta("kind") == "fuzz seed");
  const auto net = clutterest::nn::network_from_record(m.networks[0]);
  CHECK(net.architecture.implicit.widths == std::vector<int>{3, 4, 1});
}

TEST_CASE("model file: a record describing a huge network is rejected before allocating", "[reliability][fuzz]") {
  const auto raw = bytes_of(fs::path(CLUTTEREST_SOURCE_DIR) / "fuzz/corpus/model_file/raw_small.bin");
  auto m = clutterest::nn::parse_model(std::vector<std::uint8_t>(raw.begin() + 1, raw.end()));
  m.networks[0].architecture.trunk = {1 << 30};
  CHECK_THROWS_WITH(clutterest::nn::network_from_record(m.networks[0]), Catch::Contains("wrong architecture"));
}

TEST_CASE("model file: recorded fuzz inputs are accepted or rejected cleanly", "[reliability][fuzz]") {
  int replayed = 0;
  for (const char* sub : {"fuzz/corpus/model_file", "fuzz/regressions/model_file"}) {
    const fs::path dir = fs::path(CLUTTEREST_SOURCE_DIR) / sub;
    if (!fs::exists(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const auto data = bytes_of(entry.path());
      INFO(entry.path().string());
      CHECK(clutterest::fuzz::model_reader(data.data(), data.size()) == 0);
      ++replayed;
    }
  }
  CHECK(replayed >= 3);
}
