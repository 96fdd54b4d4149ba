#pragma once
// Fuzz bodies for the program-side readers (OBJ meshes, 16-bit PNG). Shared by the libFuzzer
// targets and the regression test.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

#include "clutterest_app/obj_loader.hpp"

namespace clutterest::fuzz {

inline std::string write_temp_app(const std::uint8_t* data, std::size_t size, const char* ext) {
  std::string path = "/tmp/clutterest_fuzz_app_" + std::to_string(::getpid()) + ext;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Loads the bytes as a Wavefront OBJ object. Accepting (a valid mesh) or throwing
/// clutterest::Error are the only allowed outcomes.
inline int obj_reader(const std::uint8_t* data, std::size_t size) {
  const std::string path = write_temp_app(data, size, ".obj");
  try {
    const ObjectModel m = load_obj(path);
    check_mesh(m.mesh, "fuzzed mesh");
    if (!(m.mass > 0.0f)) __builtin_trap();
  } catch (const Error&) {}
  std::remove(path.c_str());
  return 0;
}

}  // namespace clutterest::fuzz
