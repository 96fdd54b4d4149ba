#pragma once
// Errors raised at the API edge: every public entry point validates its input and throws
// clutterest::Error with what was wrong.

#include <sstream>
#include <stdexcept>
#include <string>

namespace clutterest {

/// The one exception type of clutterest. `what()` names the input and the problem.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
[[noreturn]] inline void throw_check_failure(const char* condition, const std::string& message, const char* file,
                                             int line) {
  // Only the file name, not the build machine's path.
  const char* base = file;
  for (const char* c = file; *c; ++c) {
    if (*c == '/' || *c == '\\') base = c + 1;
  }
  std::ostringstream text;
  text << message << " (check failed: " << condition << " at " << base << ":" << line << ")";
  throw Error(text.str());
}
}  // namespace detail

}  // namespace clutterest

/// Throws clutterest::Error with `message` (any expression convertible to std::string, evaluated
/// only on failure) and the text of the failed condition.
#define CLUTTEREST_CHECK(condition, message)                                                           \
  do {                                                                                                 \
    if (!(condition)) {                                                                                \
      ::clutterest::detail::throw_check_failure(#condition, std::string(message), __FILE__, __LINE__); \
    }                                                                                                  \
  } while (false)
