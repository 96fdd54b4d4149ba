// End-to-end check of eval_shapes --occluded on one easy bin scene with the shipped model: the JSON
// it writes holds every bin and method, counts that add up, and per object the split of the hidden
// extent (below a 30 % rim share it is not part of the shape, so ours equals ours_no_hidden exactly).

#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "clutterest_app/json.hpp"

namespace fs = std::filesystem;
using clutterest_app::json;

namespace eval_shapes_test {
const std::string kExeEval = std::string(CLUTTEREST_BINARY_DIR) + "/apps/eval_shapes/eval_shapes";
const std::string kDirEval = std::string(CLUTTEREST_BINARY_DIR) + "/test_out/eval_shapes";
const std::string kModelEval = std::string(CLUTTEREST_SOURCE_DIR) + "/models/default.clt";

int run(const std::string& args, const std::string& tag) {
  fs::create_directories(kDirEval);
  const std::string log = kDirEval + "/" + tag + "_" + std::to_string(::getpid()) + ".txt";
  const int status = std::system((kExeEval + " " + args + " > " + log + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
}  // namespace eval_shapes_test

TEST_CASE("eval_shapes --occluded reports every bin and method, and the hidden extent's split", "[programs][bullet]") {
  using namespace eval_shapes_test;
  INFO("build the eval_shapes target first: " + kExeEval);
  REQUIRE(fs::exists(kExeEval));
  const std::string path = kDirEval + "/occluded_" + std::to_string(::getpid()) + ".json";
  REQUIRE(eval_shapes_test::run("--occluded --scenes 1 --difficulty easy --threads 1 --truth-points 1024 --model " +
                                    kModelEval + " --json " + path,
                                "occluded") == 0);
  const json j = clutterest_app::read_json_file(path);
  const int objects = j.at("objects").get<int>();
  REQUIRE(objects >= 5);
  const char* methods[] = {"ours", "paper", "prism_implicit", "ours_no_hidden", "extruded", "visible", "oracle"};
  int binned = 0;
  for (const char* bin : {">= 0.9", "0.5-0.9", "< 0.5"})
    binned += j.at("by_visibility").at(bin).at("oracle").at("objects").get<int>();
  CHECK(binned == objects);
  for (const char* m : methods) {
    const json& all = j.at("by_visibility").at("all").at(m);
    CHECK(all.at("objects").get<int>() == objects);
    CHECK(all.at("cd_mean").get<double>() > 0.0);
  }
  // The oracle floor is below every estimate.
  CHECK(j["by_visibility"]["all"]["oracle"]["cd_mean"].get<double>() <
        j["by_visibility"]["all"]["ours"]["cd_mean"].get<double>());
  const json& u = j.at("uncertainty");
  REQUIRE(u.contains("spearman_cd"));
  REQUIRE(u.contains("auroc_occluded"));
  REQUIRE(u.contains("median_visible"));
  REQUIRE(u.contains("spearman_u_scale_cd"));
  CHECK(j.at("sensor") == "exact");  // exact depth: no processing of the frames
  CHECK(j.at("depth_processing").at("filter") == 0);
  REQUIRE(u.contains("spearman_u_scale_scale_error"));
  if (!u["median_visible"].is_null())
    CHECK((u["median_visible"].get<double>() >= 0.0 && u["median_visible"].get<double>() <= 1.0));
  REQUIRE(j.at("per_object").size() == static_cast<std::size_t>(objects));
  int below = 0;
  for (const json& o : j["per_object"]) {
    const double rim = o.at("rim_fraction").get<double>();
    CHECK((rim >= 0.0 && rim <= 1.0));
    CHECK((o.at("uncertainty").get<double>() >= 0.0 && o.at("uncertainty").get<double>() <= 1.0));
    const double iou = o.at("scale_iou").get<double>(), err = o.at("scale_error").get<double>();
    CHECK((iou > 0.0 && iou <= 1.0));
    CHECK(err >= 0.0);
    // The IoU of the scaled boxes is at most the worst axis ratio: IoU <= exp(-max |ln ratio|).
    CHECK(iou <= std::exp(-err) + 1e-4);
    if (rim < 0.3) {
      ++below;
      CHECK(o["cd"]["ours"].get<double>() == o["cd"]["ours_no_hidden"].get<double>());
    }
  }
  CHECK(below > 0);
  // Bad input: one line, exit 1.
  CHECK(eval_shapes_test::run("--occluded --scenes 0 --model " + kModelEval, "bad") == 1);
}

TEST_CASE(
    "eval_shapes --point-errors: every completed point within its distance to the view of the true surface - "
    "the measured U_shape moves no point",
    "[programs][bullet]") {
  using namespace eval_shapes_test;
  REQUIRE(fs::exists(kExeEval));
  const std::string stem = kDirEval + "/points_" + std::to_string(::getpid());
  const std::string common =
      "--occluded --scenes 1 --difficulty easy --threads 1 --truth-points 1024 --model " + kModelEval;
  REQUIRE(eval_shapes_test::run(
              common + " --estimator union-raw --json " + stem + "_raw.json --point-errors " + stem + ".csv",
              "points_raw") == 0);
  REQUIRE(eval_shapes_test::run(common + " --estimator union-calibrated --json " + stem + "_cal.json", "points_cal") ==
          0);
  std::ifstream in(stem + ".csv");
  std::string line;
  REQUIRE(std::getline(in, line));
  CHECK(line == "scene,object,visible,u_shape,d_observed_mm,d_true_mm");
  std::size_t rows = 0, near_view = 0, far_off = 0;
  bool bounded = true, in_range = true;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f[6];
    for (auto& x : f) std::getline(ss, x, ',');
    const double u = std::stod(f[3]), d_obs = std::stod(f[4]), d_true = std::stod(f[5]);
    ++rows;
    in_range = in_range && u >= 0.0 && u <= 1.0 && d_obs >= 0.0 && d_true >= 0.0 && d_true <= 50.0;
    // The observed points lie on the true surface (exact sensor): no point is farther from it than
    // from the nearest of them (the triangle inequality; 0.05 mm for rendering and print rounding).
    bounded = bounded && d_true <= d_obs + 0.05;
    near_view += d_obs < 0.5;
    far_off += d_true > 2.0;
  }
  CHECK(in_range);
  CHECK(bounded);
  CHECK(rows > 1000);
  CHECK(near_view > 100);  // the observed points themselves
  CHECK(far_off > 0);      // and guesses off the 2 mm shell
  // The calibration changes U_shape only: every object's CD is the same to the bit.
  const json raw = clutterest_app::read_json_file(stem + "_raw.json"),
             cal = clutterest_app::read_json_file(stem + "_cal.json");
  REQUIRE(raw.at("per_object").size() == cal.at("per_object").size());
  bool same_cd = true, other_u = false;
  for (std::size_t i = 0; i < raw["per_object"].size(); ++i) {
    same_cd = same_cd && raw["per_object"][i]["cd"]["ours"] == cal["per_object"][i]["cd"]["ours"];
    other_u = other_u || raw["per_object"][i]["uncertainty"] != cal["per_object"][i]["uncertainty"];
  }
  CHECK(same_cd);
  CHECK(other_u);
}

TEST_CASE("eval_shapes --sensor realistic: the loop's 4 px depth filter by default and recorded",
          "[programs][bullet]") {
  // The analytic prism estimator (the paper's column still refines 16384 proposals, minutes under
  // ASan: two runs only); that the realistic table moves no point is app/policies_test's.
  using namespace eval_shapes_test;
  REQUIRE(fs::exists(kExeEval));
  const std::string stem = kDirEval + "/realistic_" + std::to_string(::getpid());
  const std::string common =
      "--occluded --scenes 1 --difficulty easy --threads 1 --truth-points 1024 --estimator prism --model " + kModelEval;
  REQUIRE(eval_shapes_test::run(common + " --sensor realistic --json " + stem + "_filtered.json",
                                "realistic_filtered") == 0);
  // Unfiltered, and with another lambda (the fusion moves no point: the CDs compare as they would).
  REQUIRE(eval_shapes_test::run(
              common + " --sensor realistic --depth-filter 0 --fusion radial-exp-0.4 --json " + stem + "_raw.json",
              "realistic_raw") == 0);
  const json a = clutterest_app::read_json_file(stem + "_filtered.json"),
             c = clutterest_app::read_json_file(stem + "_raw.json");
  CHECK(a.at("sensor") == "realistic");
  CHECK(a.at("depth_processing").at("filter") == 4);
  CHECK(a.at("depth_processing").at("completion") == false);
  CHECK(c.at("depth_processing").at("filter") == 0);
  CHECK(a.at("fusion").at("name") == "radial-exp");
  CHECK(a.at("fusion").at("lambda").get<double>() == Approx(0.8));
  CHECK(c.at("fusion").at("name") == "radial-exp-0.4");
  CHECK(c.at("fusion").at("lambda").get<double>() == Approx(0.4));
  // The filter changes what the estimators see: some object's completion moves without it.
  REQUIRE(a.at("per_object").size() > 0);
  bool filter_matters = false;
  for (std::size_t i = 0; i < std::min(a["per_object"].size(), c["per_object"].size()); ++i)
    filter_matters = filter_matters || a["per_object"][i]["cd"]["ours"] != c["per_object"][i]["cd"]["ours"];
  CHECK(filter_matters);
  // An unknown fusion is refused before anything runs.
  CHECK(eval_shapes_test::run(common + " --fusion radial", "bad_fusion") != 0);
}

TEST_CASE("eval_shapes --calibration: reliability bins that add up, an ECE recomputed from them, the surface profile",
          "[programs]") {
  using namespace eval_shapes_test;
  REQUIRE(fs::exists(kExeEval));
  const std::string stem = kDirEval + "/calibration_" + std::to_string(::getpid());
  REQUIRE(eval_shapes_test::run("--calibration --views 4 --seed 2000003 --threads 1 --model " + kModelEval +
                                    " --json " + stem + ".json --png " + stem + ".png",
                                "calibration") == 0);
  CHECK(fs::file_size(stem + ".png") > 1000);
  const json j = clutterest_app::read_json_file(stem + ".json");
  CHECK(j.at("views") == 4);
  CHECK(j.at("per_view").size() == 4);
  for (const char* set :
       {"shape_training_queries", "shape_refined_ours", "shape_refined_paper", "scale_training_queries"}) {
    INFO(set);
    const json& r = j.at("reliability").at(set);
    const double count = r.at("count").get<double>();
    REQUIRE(count > 0);
    double n = 0.0, ece = 0.0;
    for (const json& b : r.at("bins")) {
      const double c = b.at("count").get<double>();
      n += c;
      if (c > 0)
        ece += c / count * std::abs(b.at("positive_rate").get<double>() - b.at("mean_confidence").get<double>());
    }
    CHECK(n == count);                                             // every query in one bin
    CHECK(r.at("ece").get<double>() == Approx(ece).margin(1e-9));  // ECE = sum of share x |rate - confidence|
    CHECK((r.at("ece").get<double>() >= 0.0 && r.at("ece").get<double>() <= 1.0));
  }
  // The field says "surface" more on the surface than 10 mm off it.
  const json& profile = j.at("surface_profile");
  REQUIRE(profile.size() >= 2);
  CHECK(profile.front().at("offset_mm") == 0.0);
  CHECK(profile.front().at("mean_confidence").get<double>() > profile.back().at("mean_confidence").get<double>());
  const json& paper = j.at("passing").at("paper");
  CHECK((paper.at("views_passing").get<int>() >= 0 && paper.at("views_passing").get<int>() <= 4));
  CHECK(eval_shapes_test::run("--calibration --views 0 --model " + kModelEval, "calibration_bad") == 1);
}

TEST_CASE(
    "eval_shapes held-out: every method per view with its two directed distances, whose mean is its CD, and "
    "--true-scale leaves the methods that do not un-scale alone",
    "[programs]") {
  using namespace eval_shapes_test;
  REQUIRE(fs::exists(kExeEval));
  const std::string stem = kDirEval + "/held_out_" + std::to_string(::getpid());
  for (const char* variant : {"", " --true-scale"})
    REQUIRE(eval_shapes_test::run("--views 3 --seed 1000003 --threads 1 --truth-points 1024 --model " + kModelEval +
                                      " --json " + stem + (*variant ? "_ts" : "") + ".json" + variant,
                                  "held_out") == 0);
  const json j = clutterest_app::read_json_file(stem + ".json");
  const json t = clutterest_app::read_json_file(stem + "_ts.json");
  REQUIRE(j.at("per_view").size() == 3);
  const char* methods[] = {"ours", "visible", "extruded", "prism_implicit", "oracle", "paper", "paper_seen", "union"};
  for (std::size_t v = 0; v < 3; ++v) {
    const json& pv = j["per_view"][v];
    for (const char* m : methods) {
      INFO(m);
      const double cd = pv.at(m).get<double>();
      const json& d = pv.at("directed").at(m);
      CHECK(cd == Approx(0.5 * (d[0].get<double>() + d[1].get<double>())).epsilon(1e-9));
      CHECK(cd > 0.0);
    }
    CHECK(pv.at("union_fallback").is_boolean());
    // The true factors change only what un-scales by the estimated ones.
    for (const char* m : {"visible", "extruded", "prism_implicit", "oracle"})
      CHECK(t["per_view"][v].at(m).get<double>() == pv.at(m).get<double>());
  }
  CHECK(j.at("fallback_views").contains("union"));
}
