#pragma once
// Atomic file output: write to a temporary name in the same directory, then rename over the
// target. A crash or an exception never leaves a half-written file under the final name.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <system_error>

#include <unistd.h>

#include "clutterest/core/error.hpp"

namespace clutterest_app {

/// Calls `write(tmp_path)`, which must create the file at tmp_path, then renames it to `path`.
/// On failure (exception or missing file) the temporary is removed and clutterest::Error thrown.
inline void write_atomic(const std::string& path, const std::function<void(const std::string& tmp_path)>& write) {
  CLUTTEREST_CHECK(!path.empty(), "output path is empty");
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  CLUTTEREST_CHECK(fs::is_directory(dir), "output directory '" + dir.string() + "' does not exist");
  // ".<stem>.tmp<pid><ext>": hidden, unique per process, and it keeps the extension for writers
  // that dispatch on it. Built with += : GCC 12 reports a false -Wrestrict on "." + std::string.
  std::string name = ".";
  name += target.stem().string();
  name += ".tmp";
  name += std::to_string(::getpid());
  name += target.extension().string();
  const fs::path tmp = dir / name;
  try {
    write(tmp.string());
    CLUTTEREST_CHECK(fs::exists(tmp), "writing '" + path + "' produced no file");
    std::error_code ec;
    fs::rename(tmp, target, ec);
    CLUTTEREST_CHECK(!ec, "cannot rename '" + tmp.string() + "' to '" + path + "': " + ec.message());
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

/// Writes `text` to `path` atomically.
inline void write_text_atomic(const std::string& path, const std::string& text) {
  write_atomic(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    CLUTTEREST_CHECK(out.good(), "cannot open '" + tmp + "' for writing");
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    CLUTTEREST_CHECK(out.good(), "writing '" + tmp + "' failed");
  });
}

}  // namespace clutterest_app
