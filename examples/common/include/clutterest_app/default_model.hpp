#pragma once
// Where programs find the shipped model when --model is not given: the source tree's
// models/default.clt (CLUTTEREST_DEFAULT_MODEL, generated build_paths.hpp), then next to the executable,
// then the installed share directory (<prefix>/share/clutterest/models/default.clt).

#include <filesystem>
#include <string>
#include <vector>

#include "clutterest_app/build_paths.hpp"

namespace clutterest_app {

/// Candidate paths of the default model, in search order. `argv0` locates the executable.
inline std::vector<std::filesystem::path> default_model_candidates(const char* argv0) {
  namespace fs = std::filesystem;
  std::vector<fs::path> c;
#ifdef CLUTTEREST_DEFAULT_MODEL
  c.emplace_back(CLUTTEREST_DEFAULT_MODEL);
#endif
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec && argv0) exe = fs::absolute(argv0, ec);
  if (!exe.empty()) {
    const fs::path dir = exe.parent_path();
    c.push_back(dir / "default.clt");
    c.push_back(dir / "models" / "default.clt");
    c.push_back(dir.parent_path() / "share" / "clutterest" / "models" / "default.clt");
  }
  return c;
}

/// The first existing default model, or "" when there is none.
inline std::string find_default_model(const char* argv0) {
  for (const auto& p : default_model_candidates(argv0)) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) return p.string();
  }
  return "";
}

}  // namespace clutterest_app
