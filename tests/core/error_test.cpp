#include "clutterest/core/error.hpp"

#include <catch2/catch.hpp>

#include <string>

TEST_CASE("CLUTTEREST_CHECK throws Error naming the condition and the message", "[core]") {
  const int n = -3;
  try {
    CLUTTEREST_CHECK(n > 0, "proposals must be positive, got " + std::to_string(n));
    FAIL("no exception");
  } catch (const clutterest::Error& e) {
    const std::string what = e.what();
    CHECK(what.find("proposals must be positive, got -3") != std::string::npos);
    CHECK(what.find("n > 0") != std::string::npos);
    CHECK(what.find("error_test.cpp") != std::string::npos);
  }
}

TEST_CASE("CLUTTEREST_CHECK passes silently and evaluates its message lazily", "[core]") {
  int evaluated = 0;
  auto message = [&] {
    ++evaluated;
    return std::string("never");
  };
  CHECK_NOTHROW([&] { CLUTTEREST_CHECK(1 + 1 == 2, message()); }());
  CHECK(evaluated == 0);
}
