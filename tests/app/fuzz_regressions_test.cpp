// Replays the OBJ seed corpus and every input that once crashed the OBJ fuzz target.
#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "../../fuzz/fuzz_targets_app.hpp"

namespace fs = std::filesystem;

TEST_CASE("OBJ loader: seed corpus loads to the known meshes", "[reliability][fuzz]") {
  const fs::path dir = fs::path(CLUTTEREST_SOURCE_DIR) / "fuzz/corpus/obj";
  const auto tetra = clutterest::load_obj((dir / "tetra.obj").string());
  CHECK(tetra.mesh.num_vertices() == 4);
  CHECK(tetra.mesh.num_faces() == 4);
  const auto cube = clutterest::load_obj((dir / "cube.obj").string());
  CHECK(cube.mesh.num_faces() == 12);  // six quads, triangulated
}

TEST_CASE("OBJ loader: recorded fuzz inputs and truncations are accepted or rejected cleanly", "[reliability][fuzz]") {
  int replayed = 0;
  for (const char* sub : {"fuzz/corpus/obj", "fuzz/regressions/obj"}) {
    const fs::path dir = fs::path(CLUTTEREST_SOURCE_DIR) / sub;
    if (!fs::exists(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      std::ifstream in(entry.path(), std::ios::binary);
      const std::vector<std::uint8_t> data{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
      INFO(entry.path().string());
      for (std::size_t n = 0; n <= data.size(); n += 5) {
        CHECK(clutterest::fuzz::obj_reader(data.data(), n) == 0);
      }
      ++replayed;
    }
  }
  CHECK(replayed >= 2);
}
