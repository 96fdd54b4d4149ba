// Every program turns bad input into one line on stderr and a non-zero exit: never a signal, a
// sanitizer report or a CLI11 banner. Needs the programs built (they are part of `all`).

#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {
// Test cases of one file run as parallel ctest processes: every capture file is unique.
inline std::string unique_name(const std::string& dir, const char* what) {
  static int counter = 0;
  return dir + "/" + what + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".txt";
}
const std::string kBin = std::string(CLUTTEREST_BINARY_DIR) + "/apps/";
const std::string kDir = std::string(CLUTTEREST_BINARY_DIR) + "/test_out/errors";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Run {
  int code = -1;
  bool signalled = false;
  std::string err;
};

Run run(const std::string& program, const std::string& args) {
  fs::create_directories(kDir);
  const std::string err = unique_name(kDir, "stderr");
  const std::string exe = kBin + program + "/" + program;
  const int status = std::system((exe + " " + args + " > /dev/null 2> " + err).c_str());
  Run r;
  r.signalled = !WIFEXITED(status);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err);
  return r;
}

void expect_one_line_error(const std::string& program, const std::string& args, const std::string& needle) {
  INFO(program << " " << args);
  REQUIRE(fs::exists(kBin + program + "/" + program));
  const Run r = run(program, args);
  INFO("stderr: " << r.err);
  CHECK_FALSE(r.signalled);
  CHECK(r.code != 0);
  CHECK_FALSE(r.err.empty());
  CHECK(r.err.find('\n') == r.err.size() - 1);  // exactly one line
  CHECK(r.err.rfind(program + ": ", 0) == 0);   // names the program
  CHECK(r.err.find(needle) != std::string::npos);
  CHECK(r.err.find("Sanitizer") == std::string::npos);
}

std::string write_file(const std::string& name, const std::string& content) {
  fs::create_directories(kDir);
  const std::string p = kDir + "/" + name;
  std::ofstream(p, std::ios::binary) << content;
  return p;
}
}  // namespace

TEST_CASE("programs: unknown options and malformed values are one line", "[programs]") {
  for (const char* p : {"bullet_scene", "eval_shapes", "train_model", "run_experiment", "ur5_push_loop"}) {
    expect_one_line_error(p, "--no-such-option 3", "no-such-option");
  }
  // Required options are reported first.
  expect_one_line_error("estimate_cloud", "--no-such-option 3", "--out is required");
  expect_one_line_error("estimate_cloud", "in.ply --out o.ply --no-such-option 3", "no-such-option");
  expect_one_line_error("plan_push", "--no-such-option 3", "--depth is required");
  expect_one_line_error("ur5_push_loop", "--seed banana", "banana");
  expect_one_line_error("run_experiment", "--scenes ten", "ten");
}

TEST_CASE("programs: bad values are named in one line", "[programs]") {
  expect_one_line_error("bullet_scene", "--num-objects -4", "");
  expect_one_line_error("run_experiment", "--difficulty impossible --out " + kDir + "/sweep", "impossible");
  expect_one_line_error("run_experiment", "--thresholds 0.2,1.7 --out " + kDir + "/sweep", "outside [0, 1]");
  expect_one_line_error("run_experiment", "--shard 3/2 --out " + kDir + "/sweep", "shard");
  expect_one_line_error("run_experiment", "--estimator bogus --out " + kDir + "/sweep", "bogus");
  expect_one_line_error("run_experiment", "--methods guided,random-memroy --out " + kDir + "/sweep",
                        "unknown method 'random-memroy'");
  expect_one_line_error("run_experiment", "--out " + kDir + "/confirm confirm --protocol " + kDir + "/no_protocol.json",
                        "no_protocol.json");
  const std::string readme = std::string(CLUTTEREST_SOURCE_DIR) + "/README.md";  // exists
  expect_one_line_error("plan_push",
                        "--arm ur10 --depth " + readme + " --camera " + readme + " --out " + kDir + "/plan", "ur10");
  expect_one_line_error("eval_shapes", "--views -1", "");
  expect_one_line_error("train_model", "--views -5 --work " + kDir + "/train --out " + kDir + "/m.clt", "");
  expect_one_line_error("ur5_push_loop", "--per-object -1 --out " + kDir + "/demo", "budget");
}

TEST_CASE("programs: missing, truncated and hostile files are one line", "[programs]") {
  expect_one_line_error("estimate_cloud", kDir + "/no_such_cloud.ply --out " + kDir + "/o.ply", "no_such_cloud");
  const std::string truncated =
      write_file("truncated.ply",
                 "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\n"
                 "property float y\nproperty float z\nend_header\n\x01\x02\x03");
  expect_one_line_error("estimate_cloud", truncated + " --out " + kDir + "/o.ply", "");
  const std::string junk_pcd = write_file("junk.pcd", "DATA ascii\n1 2 3\n");
  expect_one_line_error("estimate_cloud", junk_pcd + " --out " + kDir + "/o.ply", "");
  const std::string junk_model = write_file("junk.clt", std::string("CLTM\0\0\0\x7f garbage", 16));
  expect_one_line_error("estimate_cloud", truncated + " --out " + kDir + "/o.ply --model " + junk_model, "");
  expect_one_line_error("eval_shapes", "--views 2 --model " + junk_model, "");
  expect_one_line_error("ur5_push_loop", "--num-objects 2 --model " + junk_model + " --out " + kDir + "/demo", "");
  const std::string junk_png = write_file("junk.png", "\x89PNG\r\n\x1a\n not really");
  const std::string cam = write_file("camera.json", "{\"fx\": ");
  expect_one_line_error("plan_push",
                        "--depth " + junk_png + " --mask " + junk_png + " --camera " + cam +
                            " --estimator passthrough --out " + kDir + "/plan",
                        "");
  // An existing model file is never replaced unless asked (checked before any training).
  const std::string kept = write_file("kept.clt", "precious");
  expect_one_line_error("train_model", "--steps 1 --views 64 --batch 32 --work " + kDir + "/train --out " + kept,
                        "--overwrite");
  CHECK(slurp(kept) == "precious");
  // A bad starting model or view profile is named before any training.
  expect_one_line_error("train_model",
                        "--steps 1 --views 64 --batch 32 --init " + junk_model + " --work " + kDir +
                            "/train_init --out " + kDir + "/init.clt",
                        "junk.clt");
  expect_one_line_error("train_model", "--profile bogus --out " + kDir + "/p.clt", "bogus");
  expect_one_line_error("eval_shapes", "--profile bogus", "bogus");
  const std::string empty_dir = kDir + "/no_objects";
  fs::create_directories(empty_dir);
  expect_one_line_error("bullet_scene", "--objects " + empty_dir, "");
}
