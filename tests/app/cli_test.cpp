#include "clutterest_app/cli.hpp"

#include <catch2/catch.hpp>

#include <sstream>

using namespace clutterest_app;

namespace {
struct CaptureErr {
  std::stringstream buf;
  std::streambuf* old;
  CaptureErr() : old(std::cerr.rdbuf(buf.rdbuf())) {}
  ~CaptureErr() { std::cerr.rdbuf(old); }
};
}  // namespace

TEST_CASE("run_main turns exceptions into one line and an exit code", "[map]") {
  char name[] = "/usr/bin/prog";
  char* argv[] = {name, nullptr};
  {
    CaptureErr c;
    CHECK(run_main(1, argv, [](int, char**) { return 0; }) == 0);
    CHECK(c.buf.str().empty());
  }
  {
    CaptureErr c;
    CHECK(run_main(1, argv, [](int, char**) -> int { throw clutterest::Error("bad depth image"); }) == 1);
    CHECK(c.buf.str() == "prog: error: bad depth image\n");
  }
  {
    CaptureErr c;
    CHECK(run_main(1, argv, [](int, char**) -> int { throw std::runtime_error("boom"); }) == 2);
    CHECK(c.buf.str() == "prog: error: boom\n");
  }
  {
    CaptureErr c;
    CHECK(run_main(1, argv, [](int argc, char** av) {
            CLI::App app("test");
            int x = 0;
            app.add_option("--x", x)->required();
            app.parse(argc, av);
            return 0;
          }) == 2);
    CHECK(c.buf.str().find("prog: error: ") == 0);
    CHECK(c.buf.str().find("--x") != std::string::npos);
  }
}
