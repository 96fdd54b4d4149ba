// eval_segmentation on one easy bin scene: the JSON it writes holds both groups with counts that
// add up and rates in [0, 1]; bad settings or flags end with one line and a non-zero exit.

#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "clutterest_app/json.hpp"

namespace eval_segmentation_test {
namespace fs = std::filesystem;
const std::string kExe = std::string(CLUTTEREST_BINARY_DIR) + "/apps/eval_segmentation/eval_segmentation";
const std::string kDir = std::string(CLUTTEREST_BINARY_DIR) + "/test_out/eval_segmentation";

int run(const std::string& args, const std::string& tag) {
  fs::create_directories(kDir);
  const std::string log = kDir + "/" + tag + "_" + std::to_string(::getpid()) + ".txt";
  const int status = std::system((kExe + " " + args + " > " + log + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
}  // namespace eval_segmentation_test

TEST_CASE("eval_segmentation writes both groups' metrics for one scene", "[programs][bullet]") {
  namespace est = eval_segmentation_test;
  using clutterest_app::json;
  INFO("build the eval_segmentation target first: " + est::kExe);
  REQUIRE(est::fs::exists(est::kExe));
  const std::string path = est::kDir + "/one_" + std::to_string(::getpid()) + ".json";
  REQUIRE(est::run("--scenes 1 --seed 3 --difficulty easy --json " + path, "one") == 0);
  const json j = clutterest_app::read_json_file(path);
  CHECK(j.at("scenes").get<int>() == 1);
  CHECK(j.at("sensor").get<std::string>() == "exact");
  REQUIRE(j.at("per_scene").size() == 1);
  CHECK(j["per_scene"][0].at("table_found").get<bool>());
  const int all_objects = j.at("all").at("objects").get<int>();
  CHECK(all_objects >= 5);
  CHECK(j.at("visible50").at("objects").get<int>() <= all_objects);
  for (const char* group : {"all", "visible50"}) {
    const json& g = j.at(group);
    for (const char* rate : {"precision50", "recall50", "ap50", "mean_iou"}) {
      const double x = g.at(rate).get<double>();
      CHECK((x >= 0.0 && x <= 1.0));
    }
    CHECK(g.at("true_positives").get<int>() <= g.at("objects").get<int>());
    CHECK(g.at("true_positives").get<int>() <= g.at("predictions").get<int>());
    CHECK(g.at("over_segmented").get<int>() >= 0);
    CHECK(g.at("under_segmented").get<int>() >= 0);
    CHECK(g == j["per_scene"][0].at(group));  // one scene: the totals are that scene's
  }
  CHECK(j.at("settings").at("min_height").get<double>() > 0.0);
  // Invalid settings: clutterest::Error, exit 1; an unknown sensor: a parse error, exit 2.
  CHECK(est::run("--scenes 1 --min-height 0.001", "bad_height") == 1);
  CHECK(est::run("--scenes 1 --sensor kinect", "bad_sensor") == 2);
}
