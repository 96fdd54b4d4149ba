#include "clutterest_app/viewer.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "clutterest/core/random.hpp"
#include "clutterest/geometry/sampling.hpp"
#include "clutterest_app/draw.hpp"
#include "viewer_fixture.hpp"

using namespace clutterest;
using namespace clutterest_app;
using nlohmann::json;

namespace {

QuantBox box_of(const json& d) {
  QuantBox b;
  for (int a = 0; a < 3; ++a) b.min[a] = d["box"]["min"][a].get<float>(), b.step[a] = d["box"]["step"][a].get<float>();
  return b;
}

Cloud blob_cloud(const json& d, int i, const QuantBox& box) {
  return dequantize_positions(base64_decode(d["blobs"][static_cast<std::size_t>(i)].get<std::string>()), box);
}

}  // namespace

TEST_CASE("base64 round-trips every length and rejects bad text", "[viewer]") {
  for (std::size_t n = 0; n < 9; ++n) {
    std::vector<std::uint8_t> b(n);
    for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<std::uint8_t>(37 * i + 250);
    CHECK(base64_decode(base64_encode(b)) == b);
  }
  CHECK(base64_encode({'M', 'a', 'n'}) == "TWFu");
  CHECK(base64_encode({'M'}) == "TQ==");
  CHECK_THROWS_WITH(base64_decode("abc"), Catch::Contains("multiple of 4"));
  CHECK_THROWS_WITH(base64_decode("ab!d"), Catch::Contains("bad character"));
}

TEST_CASE("positions round-trip within half a quantisation step", "[viewer]") {
  Rng rng(5);
  Cloud c(3, 2000);
  auto uni = [&](double lo, double hi) { return static_cast<float>(rng.uniform(lo, hi)); };
  for (Eigen::Index i = 0; i < c.cols(); ++i) c.col(i) = Vec3(uni(-0.5, 0.5), uni(-0.5, 0.5), uni(0.0, 0.4));
  c.col(0) = Vec3(-0.5f, -0.5f, 0.0f);  // the box's corners are exact
  c.col(1) = Vec3(0.5f, 0.5f, 0.4f);
  const QuantBox box = QuantBox::around(Vec3(-0.5f, -0.5f, 0.0f), Vec3(0.5f, 0.5f, 0.4f));
  const std::vector<std::uint8_t> q = quantize_positions(c, box);
  REQUIRE(q.size() == 6 * 2000);
  const Cloud back = dequantize_positions(q, box);
  REQUIRE(back.cols() == c.cols());
  const Eigen::Array3f err = (back - c).cwiseAbs().rowwise().maxCoeff().array();
  const Eigen::Array3f bound = 0.5f * box.step.array() + 1e-6f;
  CHECK((err <= bound).all());
  CHECK(box.step.x() == Approx(1.0 / 65535));  // 15 um over the 1 m workspace
  CHECK((back.col(0) - c.col(0)).norm() < 1e-6f);
  CHECK_THROWS_WITH(quantize_positions(Cloud(Vec3(0.0f, 0.0f, 0.9f)), box),
                    Catch::Contains("outside the quantisation box"));
  CHECK_THROWS_WITH(dequantize_positions(std::vector<std::uint8_t>(7), box), Catch::Contains("not whole points"));
  // Uncertainties: one byte, error <= 1 / 510.
  Scalars u(5);
  u << 0.0f, 0.2f, 0.5f, 0.999f, 1.0f;
  const std::vector<std::uint8_t> b = quantize_unit(u);
  for (int i = 0; i < 5; ++i) CHECK(std::abs(b[static_cast<std::size_t>(i)] / 255.0f - u[i]) <= 1.0f / 510.0f + 1e-6f);
}

TEST_CASE("the embedded data parses and holds what was given", "[viewer]") {
  viewer_fixture::Episode ep = viewer_fixture::make_episode(3, 3, 800);
  ep.objects[2].name = "box_2 </script> & \"quoted\"";  // cannot end the data early
  const std::string dir = (std::filesystem::temp_directory_path() / "clutterest_viewer_test").string();
  std::filesystem::remove_all(dir);
  const ViewerFiles files = write_viewer(dir, ep.view());
  REQUIRE(std::filesystem::exists(files.html));
  std::ifstream in(files.html);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string html = ss.str();
  CHECK(files.bytes == html.size());
  CHECK(html.find("viewer_files/three.min.js") != std::string::npos);
  if (files.warning.empty()) {
    CHECK(std::filesystem::exists(dir + "/viewer_files/three.min.js"));
    CHECK(std::filesystem::exists(dir + "/viewer_files/OrbitControls.js"));
  }
  const json d = read_viewer_data(html);
  CHECK(d["format"] == "clutterest-viewer");
  CHECK(d["version"] == 1);
  REQUIRE(d["steps"].size() == 3);
  REQUIRE(d["objects"].size() == 3);
  CHECK(d["objects"][1]["name"] == "box_1");
  CHECK(d["objects"][2]["name"] == ep.objects[2].name);
  CHECK(d["objects"][1]["cd_before"].get<double>() == Approx(0.005));
  const QuantBox box = box_of(d);
  const float tol = 0.5f * box.step.maxCoeff() + 1e-6f;
  for (std::size_t s = 0; s < 3; ++s) {
    const json& js = d["steps"][s];
    REQUIRE(js["estimates"].size() == 3);
    for (std::size_t e = 0; e < 3; ++e) {
      const ObjectEstimate& x = ep.steps[s].estimates[e];
      const json& je = js["estimates"][e];
      CHECK(je["object"] == static_cast<int>(e));  // instance - 1
      CHECK(je["instance"] == x.instance);
      CHECK(je["uncertainty"].get<float>() == Approx(viewer_fixture::object_u(static_cast<int>(e))));
      const Cloud shape = blob_cloud(d, je["shape"].get<int>(), box);
      REQUIRE(shape.cols() == x.shape.points.cols());
      CHECK((shape - x.shape.points).cwiseAbs().maxCoeff() <= tol);
      const Cloud partial = blob_cloud(d, je["partial"].get<int>(), box);
      CHECK((partial - x.partial).cwiseAbs().maxCoeff() <= tol);
      const auto u = base64_decode(d["blobs"][je["shape_u"].get<std::size_t>()].get<std::string>());
      REQUIRE(u.size() == static_cast<std::size_t>(x.fused.size()));
      CHECK(std::abs(u[0] / 255.0f - x.fused[0]) <= 1.0f / 510.0f + 1e-6f);
      CHECK(blob_cloud(d, je["hidden"].get<int>(), box).cols() == 20);
    }
    CHECK(js["truth"].size() == 3);
    CHECK(js["visible"][0].get<double>() == Approx(0.5));
    const json& map = js["map"];
    CHECK(map["width"] == 250);
    CHECK(map["resolution"].get<float>() == Approx(0.004f));
    const auto texels = base64_decode(d["blobs"][map["values"].get<std::size_t>()].get<std::string>());
    CHECK(texels.size() == 250u * 250u);
    CHECK(std::count_if(texels.begin(), texels.end(), [](std::uint8_t t) { return t > 0; }) > 0);
  }
  // Pushes: planned start and end, the actual path; the last step has none.
  const Push& p0 = *ep.steps[0].push;
  const json& jp = d["steps"][0]["push"];
  for (int a = 0; a < 3; ++a) {
    CHECK(jp["start"][a].get<float>() == Approx(p0.start[a]));
    CHECK(jp["end"][a].get<float>() == Approx(p0.end()[a]));
  }
  CHECK(jp["path"].size() == 5);
  CHECK(jp["outcome"] == "executed");
  CHECK(!d["steps"][2].contains("push"));
  CHECK(d["steps"][2]["stop"] == "total_budget");
  // The truth: faces once per object, vertices per step where the object lies.
  const std::size_t fb = d["objects"][0]["faces"].get<std::size_t>();
  CHECK(base64_decode(d["blobs"][fb].get<std::string>()).size() ==
        4u * 3u * static_cast<std::size_t>(ep.objects[0].mesh.faces.cols()));
  const Cloud v = blob_cloud(d, d["steps"][1]["truth"][0]["vertices"].get<int>(), box);
  CHECK((v - transform(ep.poses[1][0], ep.objects[0].mesh.vertices)).cwiseAbs().maxCoeff() <= tol);
  // The colormap is draw.hpp's.
  CHECK(d["colormap"].size() == 9);
  CHECK(d["colormap"][8][0] == colormap(1.0f).r);
  // Unchanged clouds are stored once: objects 1 and 2 do not move at step 0 -> 1.
  CHECK(d["steps"][0]["estimates"][2]["shape"] == d["steps"][1]["estimates"][2]["shape"]);
  std::filesystem::remove_all(dir);
}

TEST_CASE("large clouds are thinned to the settings' limits", "[viewer]") {
  const viewer_fixture::Episode ep = viewer_fixture::make_episode(1, 1, 1000);
  ViewerSettings settings;
  settings.max_shape_points = 300;
  const json d = viewer_data(ep.view(), settings);
  const json& je = d["steps"][0]["estimates"][0];
  CHECK(je["points"] == 1000);
  CHECK(blob_cloud(d, je["shape"].get<int>(), box_of(d)).cols() == 250);  // every 4th
  CHECK(base64_decode(d["blobs"][je["shape_u"].get<std::size_t>()].get<std::string>()).size() == 250);
  // A page over max_bytes is written again with half the points per cloud, until it fits.
  const viewer_fixture::Episode big = viewer_fixture::make_episode(3, 3, 1500);
  const std::string dir = (std::filesystem::temp_directory_path() / "clutterest_viewer_small").string();
  ViewerSettings small;
  small.map_stride = 10;  // the maps do not shrink with the clouds
  const std::size_t full = write_viewer(dir, big.view(), small).bytes;
  small.max_bytes = full * 2 / 3;
  const ViewerFiles f = write_viewer(dir, big.view(), small);
  CHECK(f.bytes <= small.max_bytes);
  CHECK(f.bytes > full / 4);
  std::filesystem::remove_all(dir);
}

TEST_CASE("bad episodes are refused with a clear error", "[viewer]") {
  viewer_fixture::Episode ep = viewer_fixture::make_episode(2, 2, 200);
  ViewerEpisode e = ep.view();
  e.steps = {};
  CHECK_THROWS_WITH(viewer_data(e), Catch::Contains("no steps"));
  e = ep.view();
  e.poses.pop_back();
  CHECK_THROWS_WITH(viewer_data(e), Catch::Contains("poses has 1 entries for 2 steps"));
  e = ep.view();
  e.visible[1].pop_back();
  CHECK_THROWS_WITH(viewer_data(e), Catch::Contains("visible at step 1 has 1 entries for 2 objects"));
  e = ep.view();
  e.object_of = {{0, 1}, {0}};
  CHECK_THROWS_WITH(viewer_data(e), Catch::Contains("object_of has 1 entries for 2 estimates at step 1"));
  e.object_of = {{0, 1}, {0, 5}};
  CHECK_THROWS_WITH(viewer_data(e), Catch::Contains("names object 5 of 2"));
  ep.steps[1].estimates[0].fused.conservativeResize(10);
  CHECK_THROWS_WITH(viewer_data(ep.view()), Catch::Contains("estimate 0 at step 1 has 200 points but 10 fused"));
  ep = viewer_fixture::make_episode(2, 2, 200);
  ep.steps[0].estimates[1].partial(0, 0) = std::nanf("");
  CHECK_THROWS_WITH(viewer_data(ep.view()), Catch::Contains("NaN"));
  ViewerSettings bad;
  bad.map_stride = 0;
  CHECK_THROWS_WITH(viewer_data(viewer_fixture::make_episode(1, 1, 50).view(), bad), Catch::Contains("map_stride"));
}

TEST_CASE("pages share a folder under their own names, a page's data reads back, bad pages are refused", "[viewer]") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "clutterest_viewer_names";
  std::filesystem::remove_all(dir);
  const viewer_fixture::Episode a = viewer_fixture::make_episode(2, 2, 100),
                                b = viewer_fixture::make_episode(3, 1, 100);
  ViewerSettings s;
  s.file_name = "a.html";
  const ViewerFiles fa = write_viewer(dir.string(), a.view(), s);
  s.file_name = "b.html";
  const ViewerFiles fb = write_viewer(dir.string(), b.view(), s);
  CHECK(fa.html == (dir / "a.html").string());
  CHECK(fb.html == (dir / "b.html").string());
  std::ifstream ta(fa.html), tb(fb.html);
  const std::string pa((std::istreambuf_iterator<char>(ta)), {}), pb((std::istreambuf_iterator<char>(tb)), {});
  CHECK(read_viewer_data(pa)["steps"].size() == 2);
  CHECK(read_viewer_data(pb)["steps"].size() == 1);
  CHECK(read_viewer_data(pb)["objects"].size() == 3);
  for (const char* name : {"", "../x.html", "sub/x.html", "x.txt", "."}) {
    s.file_name = name;
    CHECK_THROWS_WITH(write_viewer(dir.string(), a.view(), s), Catch::Contains("file_name"));
  }
  CHECK_THROWS_WITH(read_viewer_data("<html></html>"), Catch::Contains("no clutterest-data"));
  CHECK_THROWS_WITH(read_viewer_data(pa.substr(0, pa.size() / 2)), Catch::Contains("not closed"));
  const std::string open = "id=\"clutterest-data\">";
  std::string broken = pa;
  broken.insert(broken.find(open) + open.size(), "{");
  CHECK_THROWS_WITH(read_viewer_data(broken), Catch::Contains("not a clutterest-viewer object"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("the pusher's sweep keeps the low part of the trajectory, thinned, with its last point", "[viewer]") {
  std::vector<clutterest::Vec3> tip;
  for (int i = 0; i <= 10; ++i) tip.emplace_back(0.0f, 0.0f, 0.2f - 0.02f * static_cast<float>(i));  // descend to 0
  for (int i = 1; i <= 200; ++i) tip.emplace_back(0.001f * static_cast<float>(i), 0.0f, 0.0f);       // the push
  for (int i = 1; i <= 10; ++i) tip.emplace_back(0.2f, 0.0f, 0.02f * static_cast<float>(i));         // lift
  // Low (z <= 0.03): the last two descent points (0.02, 0), the 200 push points, the first lift point.
  const std::vector<clutterest::Vec3> all = sweep_path(tip, 0.0f, 0.03f, 1000);
  REQUIRE(all.size() == 203);
  CHECK(all.front().z() == Approx(0.02f));
  CHECK(all.back().z() == Approx(0.02f));
  const std::vector<clutterest::Vec3> thin = sweep_path(tip, 0.0f, 0.03f, 64);
  CHECK(thin.size() <= 65);
  CHECK(thin.size() >= 50);
  CHECK(thin.front() == all.front());
  CHECK(thin.back() == all.back());
  for (const clutterest::Vec3& p : thin) CHECK(p.z() <= 0.03f + 1e-6f);
  CHECK(sweep_path({}, 0.0f).empty());
  CHECK_THROWS_WITH(sweep_path(tip, 0.0f, -1.0f), Catch::Contains("band"));
  CHECK_THROWS_WITH(sweep_path(tip, 0.0f, 0.03f, 1), Catch::Contains("max_points"));
}
