#pragma once
// Errors raised at the API edge: every public entry point validates its input and throws
// clutterest::Error with what was wrong.

#include <stdexcept>
#include <string>

namespace clutterest {

/// The one exception type of clutterest. `what()` names the input and the problem.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
[[noreturn]] inline void throw_check_failure(const char* condition, const std::string& message,
                                             const char* file, int line) {
  std::string text = message;
  text += " (check failed: ";
  text += condition;
  text += " at ";
  // Only the file name, not the build machine's path.
  std::string path = file;
  const auto slash = path.find_last_of("/\\");
  text += slash == std::string::npos ? path : path.substr(slash + 1);
  text += ":" + std::to_string(line) + ")";
  throw Error(text);
}
}  // namespace detail

}  // namespace clutterest

/// Throws clutterest::Error with `message` (any expression convertible to std::string, evaluated
/// only on failure) and the text of the failed condition.
#define CLUTTEREST_CHECK(condition, message)                                                \
  do {                                                                                      \
    if (!(condition)) {                                                                     \
      ::clutterest::detail::throw_check_failure(#condition, std::string(message), __FILE__, \
                                                __LINE__);                                  \
    }                                                                                       \
  } while (false)
