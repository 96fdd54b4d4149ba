// The programs' file lookup (clutterest_app/default_model.hpp): --model, then CLUTTEREST_MODEL,
// then <prefix>/share/clutterest/..., then the source tree; fake prefixes in a scratch folder.

#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <system_error>

#include "clutterest_app/default_model.hpp"

namespace fs = std::filesystem;
using namespace clutterest_app;

namespace {

// Test cases run as parallel ctest processes: one folder per process.
fs::path scratch(const std::string& name) {
  const fs::path p =
      fs::path(CLUTTEREST_BINARY_DIR) / "test_scratch" / ("default_model_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void touch(const fs::path& p) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << "x";
}

// A fake install: <root>/prefix/bin/program, <root>/src/models/default.clt.
struct Fake {
  fs::path root, exe, prefix_model, source_model;
  explicit Fake(const std::string& name)
      : root(scratch(name)),
        exe(root / "prefix" / "bin" / "program"),
        prefix_model(root / "prefix" / "share" / "clutterest" / "models" / "default.clt"),
        source_model(root / "src" / "models" / "default.clt") {}
  ~Fake() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
  Fake(const Fake&) = delete;
  Fake& operator=(const Fake&) = delete;

  DataQuery query(const std::string& option = "", std::optional<std::string> env = std::nullopt) const {
    DataQuery q;
    q.what = "model file";
    q.option_name = "--model";
    q.option = option;
    q.env_name = "CLUTTEREST_MODEL";
    q.env = std::move(env);
    q.exe = exe;
    q.share = fs::path("models") / "default.clt";
    q.source = source_model;
    return q;
  }
};

// Sets or unsets an environment variable for one scope.
struct ScopedEnv {
  std::string name;
  std::optional<std::string> old;
  ScopedEnv(const char* n, const char* value) : name(n), old(env_value(n)) {
    if (value)
      ::setenv(n, value, 1);
    else
      ::unsetenv(n);
  }
  ~ScopedEnv() {
    if (old)
      ::setenv(name.c_str(), old->c_str(), 1);
    else
      ::unsetenv(name.c_str());
  }
};

}  // namespace

TEST_CASE("lookup: without --model or the environment, the prefix comes before the source tree") {
  const Fake f("order");
  const auto c = data_candidates(f.query());
  REQUIRE(c.size() == 2);
  CHECK(c[0].path == f.prefix_model);
  CHECK(c[0].origin == "install prefix");
  CHECK(c[1].path == f.source_model);
  CHECK(c[1].origin == "source tree");

  touch(f.source_model);
  DataLookup r = locate_data(f.query());
  CHECK(r.path == f.source_model);
  CHECK(r.origin == "source tree");
  CHECK_FALSE(r.named);

  touch(f.prefix_model);  // an installed model hides the source tree's
  r = locate_data(f.query());
  CHECK(r.path == f.prefix_model);
  CHECK(r.origin == "install prefix");
  // An empty variable counts as unset.
  CHECK(locate_data(f.query("", std::string())).path == f.prefix_model);
}

TEST_CASE("lookup: --model, then CLUTTEREST_MODEL, each used without a search") {
  const Fake f("named");
  touch(f.prefix_model);
  touch(f.source_model);
  const fs::path given = f.root / "given.clt", from_env = f.root / "env.clt";
  touch(given);
  touch(from_env);

  DataLookup r = locate_data(f.query("", from_env.string()));
  CHECK(r.path == from_env);
  CHECK(r.origin == "CLUTTEREST_MODEL");
  CHECK(r.named);
  r = locate_data(f.query(given.string(), from_env.string()));
  CHECK(r.path == given);
  CHECK(r.origin == "--model");

  // A named file that is missing is an error, not a reason to look elsewhere.
  r = locate_data(f.query("", (f.root / "typo.clt").string()));
  REQUIRE_FALSE(r.found());
  REQUIRE(r.tried.size() == 1);
  CHECK_THAT(r.error(), Catch::Contains((f.root / "typo.clt").string()) && Catch::Contains("CLUTTEREST_MODEL") &&
                            Catch::Contains("unset CLUTTEREST_MODEL"));
  r = locate_data(f.query((f.root / "nope.clt").string(), from_env.string()));
  REQUIRE_FALSE(r.found());
  CHECK(r.error() == "model file '" + (f.root / "nope.clt").string() + "' (--model) not found");
  // A folder is not a model file.
  CHECK_FALSE(locate_data(f.query(f.root.string())).found());
}

TEST_CASE("lookup: nothing found names every place looked at, in one line") {
  const Fake f("missing");
  const DataLookup r = locate_data(f.query());
  REQUIRE_FALSE(r.found());
  const std::string e = r.error();
  CHECK(e == "no model file found (no --model, CLUTTEREST_MODEL unset); looked at '" + f.prefix_model.string() +
                 "' (install prefix), '" + f.source_model.string() + "' (source tree)");
  CHECK(e.find('\n') == std::string::npos);
  try {
    require_data(f.query());
    FAIL("require_data did not throw");
  } catch (const clutterest::Error& err) {
    CHECK(std::string(err.what()).find(e) != std::string::npos);
  }
  // Neither an executable nor a source tree: nothing to look at, and it says so.
  DataQuery q = f.query();
  q.exe.clear();
  q.source.clear();
  CHECK_THAT(locate_data(q).error(), Catch::Contains("looked at nothing"));
}

TEST_CASE("lookup: folders (the plot scripts) under the prefix, then the source tree") {
  const Fake f("folders");
  DataQuery q;
  q.what = "plot scripts folder";
  q.exe = f.exe;
  q.share = "plots";
  q.source = f.root / "src" / "plots";
  q.directory = true;
  CHECK(locate_data(q).error() == "no plot scripts folder found; looked at '" +
                                      (f.root / "prefix" / "share" / "clutterest" / "plots").string() +
                                      "' (install prefix), '" + q.source.string() + "' (source tree)");
  fs::create_directories(q.source);
  CHECK(locate_data(q).path == q.source);
  fs::create_directories(f.root / "prefix" / "share" / "clutterest" / "plots");
  CHECK(locate_data(q).origin == "install prefix");
  // The real query: the build tree's programs have no prefix, so they use the source tree's scripts.
  const DataLookup real = locate_data(plot_scripts_query());
  REQUIRE(real.found());
  CHECK(real.path == fs::path(CLUTTEREST_SOURCE_DIR) / "apps" / "run_experiment" / "plots");
}

TEST_CASE("lookup: the programs' model query reads CLUTTEREST_MODEL and the running executable") {
  const Fake f("env");
  const fs::path m = f.root / "from_env.clt";
  touch(m);
  const fs::path exe = executable_path();
  REQUIRE(fs::is_regular_file(exe));
  CHECK(exe.filename() == "test_app");
  {
    const ScopedEnv env("CLUTTEREST_MODEL", m.c_str());
    const DataLookup r = locate_model("", nullptr);
    CHECK(r.path == m);
    CHECK(r.origin == "CLUTTEREST_MODEL");
    CHECK(model_path("", nullptr) == m.string());
    CHECK_THROWS_AS(model_path((f.root / "x.clt").string(), nullptr), clutterest::Error);  // --model first
  }
  {
    const ScopedEnv env("CLUTTEREST_MODEL", nullptr);
    const DataLookup r = locate_model("", nullptr);
    REQUIRE(r.tried.size() == 2);
    CHECK(r.tried[0].path == exe.parent_path().parent_path() / "share" / "clutterest" / "models" / "default.clt");
    CHECK(r.tried[1].path == fs::path(CLUTTEREST_DEFAULT_MODEL));
    CHECK(r.path == fs::path(CLUTTEREST_DEFAULT_MODEL));  // the build tree has no prefix: the source tree's
    CHECK(r.origin == "source tree");
  }
}
