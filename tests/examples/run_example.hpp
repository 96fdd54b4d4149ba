#pragma once
// Runs a built example (examples/NN_name/name) and reads numbers off its output lines.

#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace example_test {

struct Output {
  int code = -1;
  std::string out;  ///< stdout and stderr
};

/// A scratch directory of this process (test cases run as parallel ctest processes).
inline std::string scratch() {
  // A path, not string concatenation: GCC 12 reports a false -Wstringop-overflow for the inlined
  // std::string operator+ when the build directory's name is short (a clone in /tmp).
  const std::filesystem::path dir =
      std::filesystem::path(CLUTTEREST_BINARY_DIR) / "test_out" / "examples" / std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  return dir.string();
}

inline Output run(const std::string& example, const std::string& program, const std::string& args = "") {
  const std::string exe = std::string(CLUTTEREST_EXAMPLES_BINARY_DIR) + "/" + example + "/" + program;
  INFO("the test_examples target builds the examples: " << exe);
  REQUIRE(std::filesystem::exists(exe));
  const std::string log = scratch() + "/" + program + ".txt";
  const int status = std::system((exe + " " + args + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream s;
  s << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, s.str()};
}

/// The lines of `text` that start with `prefix`.
inline std::vector<std::string> lines_starting(const std::string& text, const std::string& prefix) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(prefix, 0) == 0) out.push_back(line);
  return out;
}

/// Every number in `line` after its first `after`.
inline std::vector<double> numbers(const std::string& line, const std::string& after = "") {
  const std::size_t at = line.find(after);
  REQUIRE(at != std::string::npos);
  const std::string tail = line.substr(at + after.size());
  static const std::regex number(R"([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)");
  std::vector<double> out;
  for (std::sregex_iterator it(tail.begin(), tail.end(), number), end; it != end; ++it)
    out.push_back(std::stod(it->str()));
  return out;
}

/// The numbers of the one line that starts with `prefix`.
inline std::vector<double> numbers_of(const std::string& text, const std::string& prefix) {
  const std::vector<std::string> l = lines_starting(text, prefix);
  INFO(text);
  REQUIRE(l.size() == 1);
  return numbers(l.front(), prefix);
}

}  // namespace example_test
