#pragma once
// Fuzz bodies for the cloud file readers (PCL adapter). Shared by the libFuzzer targets and by
// the regression test that replays every input that once crashed.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

#include "clutterest/pcl/io.hpp"

namespace clutterest::fuzz {

/// Writes `data` to a private temporary file with the given extension and returns its path.
inline std::string write_temp(const std::uint8_t* data, std::size_t size, const char* ext) {
  std::string path = "/tmp/clutterest_fuzz_" + std::to_string(::getpid()) + ext;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Reads the bytes as a PLY and as a PCD file. Accepting or throwing clutterest::Error are the
/// only allowed outcomes; anything else (a crash, another exception, a sanitizer report) is a bug.
inline int cloud_readers(const std::uint8_t* data, std::size_t size) {
  for (const char* ext : {".ply", ".pcd"}) {
    const std::string path = write_temp(data, size, ext);
    try {
      const Cloud c = read_cloud(path);
      if (!c.allFinite()) __builtin_trap();  // the reader promised finite points
    } catch (const Error&) {}
    std::remove(path.c_str());
  }
  return 0;
}

}  // namespace clutterest::fuzz
