// End-to-end check of apps/ur5_push_loop (README command 1) on a small easy scene with the
// shipped model: run as a process, its summary.json and files read back; same seed, same run;
// bad input ends with one line on stderr and a non-zero exit. Needs the ur5_push_loop target
// built (it is part of `all`).

#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "clutterest_app/json.hpp"

namespace fs = std::filesystem;
using clutterest_app::json;

namespace {
// Test cases of one file run as parallel ctest processes: every capture file is unique.
inline std::string unique_name(const std::string& dir, const char* what) {
  static int counter = 0;
  return dir + "/" + what + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".txt";
}
const std::string kExe = std::string(CLUTTEREST_BINARY_DIR) + "/apps/ur5_push_loop/ur5_push_loop";
const std::string kDir = std::string(CLUTTEREST_BINARY_DIR) + "/test_out/ur5_push_loop";
const std::string kModel = std::string(CLUTTEREST_SOURCE_DIR) + "/models/default.clt";

struct Run {
  int code = -1;
  bool signalled = false;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Run run(const std::string& args) {
  fs::create_directories(kDir);
  const std::string out = unique_name(kDir, "stdout"), err = unique_name(kDir, "stderr");
  const int status = std::system((kExe + " " + args + " > " + out + " 2> " + err).c_str());
  Run r;
  r.signalled = !WIFEXITED(status);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// A small easy scene: 5 objects, at most 3 pushes (the full demo is scripts/run-demo).
const std::string kArgs = " --scene easy --num-objects 5 --max-pushes 3 --seed 3 --threads 1 --model " + kModel;
}  // namespace

TEST_CASE("ur5_push_loop writes a valid summary.json on an easy scene", "[programs][bullet]") {
  INFO("build the ur5_push_loop target first: " + kExe);
  REQUIRE(fs::exists(kExe));
  const std::string out = kDir + "/easy";
  fs::remove_all(out);
  const Run r = run(kArgs + " --out " + out);
  INFO(r.out + r.err);
  REQUIRE(r.code == 0);

  const json s = json::parse(slurp(out + "/summary.json"));
  for (const char* key : {"scene", "settings", "motions", "executed", "cd_before", "cd_after", "better_rate", "objects",
                          "steps", "stop"}) {
    INFO(key);
    CHECK(s.contains(key));
  }
  // Each fact once: the seed under "scene", the strategy under "settings", the motions and the
  // mean CD under one name each.
  for (const char* key : {"seed", "strategy", "pushes", "mean_cd_before", "mean_cd_after"}) {
    INFO(key);
    CHECK_FALSE(s.contains(key));
  }
  CHECK(s["scene"]["seed"].get<int>() == 3);
  CHECK(s["settings"]["strategy"].get<std::string>() == "guided");
  CHECK(s["settings"]["estimator"].get<std::string>() == "union-calibrated");  // the default since 2026-12-24
  CHECK(s["scene"]["objects"].get<int>() == 5);

  const int motions = s["motions"].get<int>();
  CHECK(motions >= 1);
  CHECK(motions <= 3);
  CHECK(motions >= s["executed"].get<int>());
  const json& steps = s["steps"];
  REQUIRE(steps.size() == static_cast<std::size_t>(motions) + 1);  // one observation after each push
  CHECK(s["stop"].get<std::string>() != "none");

  // Per-object budget (2) on the tracks, and every step's images.
  std::map<int, int> per_track;
  for (const json& st : steps) {
    const int i = st["index"].get<int>();
    char name[64];
    for (const char* what : {"rgb", "height", "uncertainty"}) {
      std::snprintf(name, sizeof name, "/step_%02d_%s.png", i, what);
      CHECK(fs::exists(out + name));
    }
    if (st.contains("push_track")) ++per_track[st["push_track"].get<int>()];
  }
  for (const auto& [track, n] : per_track) {
    INFO("track " << track);
    CHECK(n <= 2);
  }

  // One row per true object; CD finite, positive; mean and better rate consistent with the rows.
  const json& objects = s["objects"];
  REQUIRE(objects.size() == 5u);
  double before = 0.0, after = 0.0;
  int evaluated = 0, better = 0;
  for (const json& o : objects) {
    CHECK(fs::exists(out + "/truth_" + std::to_string(o["object"].get<int>()) + ".ply"));
    if (!o.value("evaluated", false)) continue;
    const double b = o["cd_before"].get<double>(), a = o["cd_after"].get<double>();
    CHECK(std::isfinite(b));
    CHECK(b > 0.0);
    CHECK(std::isfinite(a));
    CHECK(a > 0.0);
    before += b, after += a, ++evaluated, better += a < b - s["better_tolerance"].get<double>() ? 1 : 0;
    const double vf = o["visible_fraction_before"].get<double>();
    CHECK((vf >= 0.0 && vf <= 1.0));
  }
  REQUIRE(evaluated > 0);
  CHECK(s["cd_before"].get<double>() == Approx(before / evaluated).epsilon(1e-9));
  CHECK(s["cd_after"].get<double>() == Approx(after / evaluated).epsilon(1e-9));
  CHECK(s["better_rate"].get<double>() == Approx(static_cast<double>(better) / evaluated).epsilon(1e-9));
  CHECK(s["cd_before"].get<double>() < 0.05);  // metres: a working estimator, not noise
  CHECK(s["cd_floor"].get<double>() > 0.0);
  CHECK(s["cd_floor"].get<double>() < s["cd_before"].get<double>());
  CHECK(s["visible_fraction"]["mean"].get<double>() > 0.0);
  CHECK(fs::exists(out + "/report.md"));

  SECTION("same seed, same run") {
    const std::string out2 = kDir + "/easy_again";
    fs::remove_all(out2);
    const Run r2 = run(kArgs + " --out " + out2);
    REQUIRE(r2.code == 0);
    const json s2 = json::parse(slurp(out2 + "/summary.json"));
    CHECK(s2["steps"] == s["steps"]);
    CHECK(s2["objects"] == s["objects"]);
  }
}

TEST_CASE("ur5_push_loop without pushes says so in report.md, the support rule is recorded", "[programs][bullet]") {
  const std::string out = kDir + "/no_push";
  fs::remove_all(out);
  const Run r =
      run(" --scene easy --num-objects 4 --max-pushes 0 --seed 3 --threads 1 --model " + kModel + " --out " + out);
  REQUIRE(r.code == 0);
  const std::string md = slurp(out + "/report.md");
  CHECK(md.find("no push made") != std::string::npos);
  CHECK(md.find("nan") == std::string::npos);
  const json s = json::parse(slurp(out + "/summary.json"));
  CHECK(s["motions"] == 0);
  CHECK(s.dump().find("\"support\":true") != std::string::npos);
}

TEST_CASE("ur5_push_loop from depth alone counts the segmentation's errors in every step", "[programs][bullet]") {
  const std::string out = kDir + "/remembering";
  fs::remove_all(out);
  const Run r = run(kArgs + " --segmentation remembering --sensor realistic --out " + out);
  REQUIRE(r.code == 0);
  const json s = json::parse(slurp(out + "/summary.json"));
  CHECK(s["settings"]["segmentation"] == "remembering");
  CHECK(s["settings"]["estimator"] == "union-calibrated-realistic");  // the realistic sensor's default
  REQUIRE(s["steps"].size() >= 2);
  for (const json& st : s["steps"]) {
    REQUIRE(st.contains("segmentation"));
    const json& g = st["segmentation"];
    CHECK(g["segments"].get<int>() >= 1);
    CHECK(g["unmatched"].get<int>() >= 0);
    CHECK(g["unmatched"].get<int>() <= g["segments"].get<int>());
    CHECK(g["under_segmented"].get<int>() >= 0);
    CHECK(g["over_segmented"].get<int>() >= 0);
  }
  // The renderer's masks: no counts.
  const std::string given = kDir + "/given_counts";
  fs::remove_all(given);
  REQUIRE(run(" --scene easy --num-objects 4 --max-pushes 0 --seed 3 --threads 1 --model " + kModel + " --out " + given)
              .code == 0);
  CHECK_FALSE(json::parse(slurp(given + "/summary.json"))["steps"][0].contains("segmentation"));
}

TEST_CASE("ur5_push_loop turns bad input into one line on stderr", "[programs][bullet]") {
  REQUIRE(fs::exists(kExe));
  for (const std::string& bad :
       {std::string(" --model ") + kDir + "/no_such_model.clt", std::string(" --threshold 1.5"),
        std::string(" --max-pushes -1"), std::string(" --scene impossible"), std::string(" --segmentation pcl")}) {
    INFO(bad);
    const Run r = run(" --scene easy --num-objects 2 --out " + kDir + "/bad" + bad);
    CHECK_FALSE(r.signalled);
    CHECK(r.code != 0);
    CHECK_FALSE(r.err.empty());
    CHECK(r.err.find("AddressSanitizer") == std::string::npos);
    CHECK(r.err.find("runtime error") == std::string::npos);
  }
  // A model file that is not one: a clear error, nothing written over it.
  const std::string junk = kDir + "/junk.clt";
  fs::create_directories(kDir);
  { std::ofstream(junk) << "not a model"; }
  const Run r = run(" --scene easy --num-objects 2 --out " + kDir + "/bad --model " + junk);
  CHECK(r.code != 0);
  CHECK(r.err.find('\n') == r.err.size() - 1);  // exactly one line
  CHECK(slurp(junk) == "not a model");
}
