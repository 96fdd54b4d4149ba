// End-to-end check of apps/plan_push: inputs rendered from a scripted scene, the program run
// as a process, its outputs read back. Needs the plan_push target built (it is part of `all`).

#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "clutterest/explore/scripted_world.hpp"
#include "clutterest/sensing/sensor_model.hpp"
#include "clutterest_app/json.hpp"
#include "clutterest_app/atomic_file.hpp"
#include "clutterest_app/png.hpp"

using namespace clutterest;
using namespace clutterest_app;
namespace fs = std::filesystem;

namespace {
// Test cases of one file run as parallel ctest processes: every capture file is unique.
inline std::string unique_name(const std::string& dir, const char* what) {
  static int counter = 0;
  return dir + "/" + what + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".txt";
}
const std::string kExe = std::string(CLUTTEREST_BINARY_DIR) + "/apps/plan_push/plan_push";
const std::string kDir = std::string(CLUTTEREST_BINARY_DIR) + "/test_out/plan_push";

void write_inputs(const std::string& dir, const Observation& obs) {
  fs::create_directories(dir);
  Image<std::uint16_t> depth(obs.depth.width, obs.depth.height, 0);
  for (std::size_t i = 0; i < depth.data.size(); ++i) {
    depth.data[i] = static_cast<std::uint16_t>(std::lround(obs.depth.data[i] * 1000.0f));
  }
  write_png_gray16(dir + "/depth.png", depth);
  write_png_gray16(dir + "/mask.png", obs.mask);
  write_text_atomic(dir + "/camera.json", to_json(obs.camera).dump(2));
}

struct Run {
  int code = -1;
  std::string err;
};
Run run(const std::string& args) {
  const std::string err = unique_name(kDir, "stderr");
  const int status = std::system((kExe + " " + args + " > /dev/null 2> " + err).c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err);
  std::stringstream s;
  s << in.rdbuf();
  r.err = s.str();
  return r;
}
}  // namespace

TEST_CASE("plan_push end to end on a scripted scene", "[explorer]") {
  INFO("build the plan_push target first: " + kExe);
  REQUIRE(fs::exists(kExe));
  ScriptedWorld world({ScriptedObject::box({-0.05f, 0.0f}, {0.05f, 0.07f, 0.1f}, 0.3f),
                       ScriptedObject::box({0.02f, 0.0f}, {0.06f, 0.06f, 0.05f}),
                       ScriptedObject::cylinder({0.0f, 0.08f}, 0.06f, 0.08f)});
  const std::string in = kDir + "/in";
  write_inputs(in, world.observe());
  const std::string out = kDir + "/out";
  fs::remove_all(out);
  const std::string common = "--depth " + in + "/depth.png --mask " + in + "/mask.png --camera " + in +
                             "/camera.json --estimator passthrough --threads 1";
  const Run ok = run(common + " --out " + out);
  INFO(ok.err);
  REQUIRE(ok.code == 0);
  for (const char* f : {"uncertainty.png", "height.png", "instance.png", "plan.json", "viewer.html", "completed_1.ply",
                        "completed_2.ply", "completed_3.ply"}) {
    CHECK(fs::exists(out + "/" + f));
  }
  const json plan = read_json_file(out + "/plan.json");
  CHECK(plan.at("stop") == "none");
  REQUIRE(plan.at("push").is_object());
  const Push p = push_from_json(plan.at("push"));
  CHECK(p.distance == Approx(0.15f));
  CHECK(plan.at("objects").size() == 3);
  CHECK(plan.at("checks").back().at("feasible") == true);
  const GrayPng u = read_png_gray(out + "/uncertainty.png");
  CHECK(u.image.width == 500);

  // Exposure strategy and the shape-scene FCL check also run.
  CHECK(run(common + " --out " + out + "2 --strategy exposure --checker fcl-shapes").code == 0);
  // The depth smoothing inside each mask runs and is recorded; a radius out of range is refused.
  REQUIRE(run(common + " --out " + out + "4 --depth-filter 4").code == 0);
  CHECK(read_json_file(out + "4/plan.json").at("depth_filter") == 4);
  CHECK(read_json_file(out + "4/plan.json").at("objects").size() == 3);
  CHECK(run(common + " --out " + out + "5 --depth-filter 40").code != 0);
  // A threshold nobody exceeds: no push, stop reason recorded.
  REQUIRE(run(common + " --out " + out + "3 --threshold 1").code == 0);
  CHECK(read_json_file(out + "3/plan.json").at("push").is_null());
  CHECK(read_json_file(out + "3/plan.json").at("stop") == "all_certain");
}

TEST_CASE("plan_push from a real camera's files: depth in millimetres, intrinsics, no masks", "[explorer]") {
  REQUIRE(fs::exists(kExe));
  ScriptedWorld world({ScriptedObject::box({-0.1f, 0.0f}, {0.08f, 0.1f, 0.1f}, 0.3f),
                       ScriptedObject::box({0.08f, 0.02f}, {0.07f, 0.07f, 0.06f}),
                       ScriptedObject::cylinder({0.0f, 0.14f}, 0.05f, 0.09f)});
  Observation obs = world.observe();
  // What a D435 would have delivered: noise, quantisation, shadows, lost edges and walls.
  obs.depth = apply_sensor(obs.depth, obs.camera, SensorModel::realsense_d435(), 11);
  const std::string in = kDir + "/camera_in";
  write_inputs(in, obs);
  fs::remove(in + "/mask.png");  // a real camera has none
  const std::string out = kDir + "/camera_out";
  fs::remove_all(out);
  const Run r =
      run("--depth " + in + "/depth.png --camera " + in +
          "/camera.json --masks auto --depth-completion --depth-filter 4 --estimator prism --arm none --threshold 0.05 "
          "--threads 1 --out " +
          out);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const json plan = read_json_file(out + "/plan.json");
  CHECK(plan.at("objects").size() == 3);  // segmented from the depth alone
  CHECK(plan.at("depth_filter") == 4);
  CHECK(plan.at("depth_completion").at("lost").get<int>() > 0);
  CHECK(plan.at("depth_completion").at("filled").get<int>() <= plan.at("depth_completion").at("lost").get<int>());
  REQUIRE(plan.at("push").is_object());
  CHECK(plan.at("checks").back().at("feasible") == true);
  CHECK(fs::exists(out + "/viewer.html"));
}

TEST_CASE("plan_push: bad inputs end with one clear line and a non-zero exit", "[explorer]") {
  INFO("build the plan_push target first: " + kExe);
  REQUIRE(fs::exists(kExe));
  ScriptedWorld world({ScriptedObject::box({0.0f, 0.0f}, {0.05f, 0.05f, 0.05f})});
  const std::string in = kDir + "/bad";
  write_inputs(in, world.observe());
  const std::string out = " --out " + kDir + "/bad_out --estimator passthrough";
  auto one_line = [](const Run& r) {
    return std::count(r.err.begin(), r.err.end(), '\n') == 1 && r.err.find("error: ") != std::string::npos;
  };
  // Camera of another size.
  Camera small = Camera::top_down();
  small.intrinsics.width = 320;
  write_text_atomic(in + "/small.json", to_json(small).dump());
  Run r = run("--depth " + in + "/depth.png --mask " + in + "/mask.png --camera " + in + "/small.json" + out);
  CHECK(r.code == 1);
  CHECK(one_line(r));
  CHECK_THAT(r.err, Catch::Contains("but the camera is 320 x 640"));
  // 8-bit depth.
  Image<std::uint8_t> px(2, 2, 0);
  px.data = {1, 2, 3, 4};
  write_png_gray8(in + "/depth8.png", px);
  r = run("--depth " + in + "/depth8.png --mask " + in + "/mask.png --camera " + in + "/camera.json" + out);
  CHECK(r.code == 1);
  CHECK(one_line(r));
  CHECK_THAT(r.err, Catch::Contains("16-bit"));
  // Broken camera JSON.
  write_text_atomic(in + "/broken.json", "{\"width\": 640,");
  r = run("--depth " + in + "/depth.png --mask " + in + "/mask.png --camera " + in + "/broken.json" + out);
  CHECK(r.code == 1);
  CHECK(one_line(r));
  CHECK_THAT(r.err, Catch::Contains("cannot parse JSON"));
  // Missing model.
  r = run("--depth " + in + "/depth.png --mask " + in + "/mask.png --camera " + in +
          "/camera.json --model /nonexistent.clt --out " + kDir + "/bad_out");
  CHECK(r.code == 1);
  CHECK(one_line(r));
  CHECK_THAT(r.err, Catch::Contains("not found"));
  // Missing file (CLI11's own check): non-zero too.
  r = run("--depth /nonexistent.png --mask " + in + "/mask.png --camera " + in + "/camera.json" + out);
  CHECK(r.code != 0);
}

namespace {
// An axis-aligned box of full extents `size` standing on the table at (x, y), as an .obj file.
void write_box_obj(const std::string& path, float x, float y, Vec3 size) {
  std::ostringstream s;
  for (int i = 0; i < 8; ++i)
    s << "v " << x + ((i & 1) ? 0.5f : -0.5f) * size.x() << ' ' << y + ((i & 2) ? 0.5f : -0.5f) * size.y() << ' '
      << ((i & 4) ? size.z() : 0.0f) << '\n';
  // Outward faces (1-based corner indices: bit 0 = +x, bit 1 = +y, bit 2 = +z).
  s << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
  write_text_atomic(path, s.str());
}
}  // namespace

TEST_CASE("plan_push --truth scores every true object with the library's rule", "[explorer]") {
  REQUIRE(fs::exists(kExe));
  ScriptedWorld world({ScriptedObject::box({-0.06f, 0.0f}, {0.05f, 0.07f, 0.1f}),
                       ScriptedObject::box({0.04f, 0.02f}, {0.06f, 0.06f, 0.05f})});
  const std::string in = kDir + "/truth_in";
  write_inputs(in, world.observe());
  write_box_obj(in + "/a.obj", -0.06f, 0.0f, Vec3(0.05f, 0.07f, 0.1f));
  write_box_obj(in + "/b.obj", 0.04f, 0.02f, Vec3(0.06f, 0.06f, 0.05f));
  // Instance 7 is not in the mask (hidden) and lies 0.4 m from every estimated point: each of its
  // samples pays the cap, so its penalty is exactly missing_cap (0.1 m) and cap^2.
  write_box_obj(in + "/far.obj", 0.0f, 0.0f, Vec3(0.04f, 0.04f, 0.04f));
  write_text_atomic(in + "/truth.json",
                    R"({"objects": [{"instance": 1, "mesh": "a.obj"}, {"instance": 2, "mesh": "b.obj"},
                        {"instance": 7, "mesh": "far.obj", "pose": [[1, 0, 0, 0.4], [0, 1, 0, 0.4], [0, 0, 1, 0], [0, 0, 0, 1]]}]})");
  const std::string common = "--depth " + in + "/depth.png --mask " + in + "/mask.png --camera " + in +
                             "/camera.json --estimator passthrough --threads 1 --truth-points 4096";
  const Run ok = run(common + " --out " + kDir + "/truth_out --truth " + in + "/truth.json");
  INFO(ok.err);
  REQUIRE(ok.code == 0);
  const json score = read_json_file(kDir + "/truth_out/plan.json").at("score");
  REQUIRE(score.at("objects").size() == 3);
  {  // viewer.html holds the truth and the estimates, matched by instance
    std::ifstream in_html(kDir + "/truth_out/viewer.html");
    std::stringstream ss;
    ss << in_html.rdbuf();
    const std::string html = ss.str(), open = "id=\"clutterest-data\">";
    const std::size_t a = html.find(open), b = html.find("</script>", a);
    REQUIRE(a != std::string::npos);
    const json view = json::parse(html.substr(a + open.size(), b - a - open.size()));
    REQUIRE(view.at("objects").size() == 3);
    CHECK(view.at("objects")[2].at("id") == 7);
    CHECK(view.at("objects")[0].at("cd_before").get<double>() == Approx(score.at("objects")[0].at("cd").get<double>()));
    REQUIRE(view.at("steps").size() == 1);
    CHECK(view.at("steps")[0].at("truth").size() == 3);
    for (const json& e : view.at("steps")[0].at("estimates")) CHECK(e.at("object") == e.at("instance").get<int>() - 1);
  }
  for (int k = 0; k < 2; ++k) {
    const json& o = score.at("objects")[static_cast<std::size_t>(k)];
    CHECK(o.at("instance") == k + 1);
    CHECK(o.at("state") == "estimated");
    // Visible points only: the top is right, the walls and bottom are missing (a few mm).
    CHECK(o.at("cd").get<double>() > o.at("floor").get<double>());
    CHECK(o.at("cd").get<double>() < 0.03);
  }
  const json& far = score.at("objects")[2];
  CHECK(far.at("state") == "missing");
  CHECK(far.at("cd").get<double>() == Approx(0.1).epsilon(1e-9));
  CHECK(far.at("cd_sq").get<double>() == Approx(0.01).epsilon(1e-9));
  const double mean =
      (score.at("objects")[0].at("cd").get<double>() + score.at("objects")[1].at("cd").get<double>() + 0.1) / 3.0;
  CHECK(score.at("cd_mean").get<double>() == Approx(mean).epsilon(1e-9));
  CHECK(score.at("points") == 4096);

  // A listed instance twice, a missing mesh: one clear line, exit 1.
  write_text_atomic(in + "/twice.json",
                    R"({"objects": [{"instance": 1, "mesh": "a.obj"}, {"instance": 1, "mesh": "b.obj"}]})");
  Run r = run(common + " --out " + kDir + "/truth_bad --truth " + in + "/twice.json");
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("instance 1 is listed twice"));
  write_text_atomic(in + "/nomesh.json", R"({"objects": [{"instance": 1, "mesh": "nothere.obj"}]})");
  r = run(common + " --out " + kDir + "/truth_bad --truth " + in + "/nomesh.json");
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("nothere.obj"));
}
