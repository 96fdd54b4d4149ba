#pragma once
// A marked section of a markdown file that a program rewrites in place, and the tables' number format.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "clutterest_app/atomic_file.hpp"

namespace eval_shapes {

/// Metres as millimetres with two decimals ("-" when not finite): the tables' cells.
inline std::string mm(double metres) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", 1e3 * metres);
  return std::isfinite(metres) ? b : "-";
}

/// Replaces the text between <!-- marker:begin --> and <!-- marker:end --> in `path` (appends the
/// block when absent; creates the file when missing).
inline void write_markdown_section(const std::string& path, const std::string& body,
                                   const std::string& marker = "eval_shapes") {
  const std::string begin = "<!-- " + marker + ":begin -->", end = "<!-- " + marker + ":end -->";
  std::string text;
  {
    std::ifstream f(path);
    if (f) {
      std::stringstream ss;
      ss << f.rdbuf();
      text = ss.str();
    }
  }
  const std::string block = begin + "\n" + body + end;
  const auto a = text.find(begin), b = text.find(end);
  if (a != std::string::npos && b != std::string::npos && b > a) {
    text = text.substr(0, a) + block + text.substr(b + end.size());
  } else {
    if (text.empty()) text = "# Results\n\n";
    text += "\n" + block + "\n";
  }
  clutterest_app::write_text_atomic(path, text);
}

}  // namespace eval_shapes
