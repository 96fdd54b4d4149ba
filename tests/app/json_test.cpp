#include "clutterest_app/json.hpp"

#include <catch2/catch.hpp>

using namespace clutterest;
using namespace clutterest_app;

TEST_CASE("camera JSON round trip and forms of the pose", "[map]") {
  const Camera top = Camera::top_down();
  const Camera back = camera_from_json(to_json(top));
  CHECK(back.intrinsics.fx == top.intrinsics.fx);
  CHECK(back.intrinsics.width == top.intrinsics.width);
  CHECK(back.camera_to_world.matrix().isApprox(top.camera_to_world.matrix()));
  json j = json::parse(R"({"intrinsics": {"width": 4, "height": 3, "fx": 2, "fy": 2, "cx": 1.5, "cy": 1},
    "camera_to_world": {"translation": [0, 0, 1], "rotation": [[1, 0, 0], [0, -1, 0], [0, 0, -1]]}})");
  const Camera c = camera_from_json(j);
  CHECK(c.intrinsics.height == 3);
  CHECK(c.camera_to_world.translation().z() == 1.0f);
  j["camera_to_world"] = json::parse("[1,0,0,0, 0,1,0,0, 0,0,1,2, 0,0,0,1]");
  CHECK(camera_from_json(j).camera_to_world.translation().z() == 2.0f);
}

TEST_CASE("camera JSON errors are clear", "[map]") {
  json j = to_json(Camera::top_down());
  j.erase("fx");
  CHECK_THROWS_WITH(camera_from_json(j), Catch::Contains("missing \"fx\""));
  j = to_json(Camera::top_down());
  j["fy"] = -1;
  CHECK_THROWS_WITH(camera_from_json(j), Catch::Contains("focal"));
  j = to_json(Camera::top_down());
  j["camera_to_world"] = json::parse("[[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]");
  CHECK_THROWS_WITH(camera_from_json(j), Catch::Contains("orthonormal"));
  j["camera_to_world"] = json::parse("[1,2,3]");
  CHECK_THROWS_WITH(camera_from_json(j), Catch::Contains("4 x 4"));
  CHECK_THROWS_WITH(read_json_file("/nonexistent.json"), Catch::Contains("cannot open"));
}

TEST_CASE("push JSON round trip", "[map]") {
  Push p;
  p.start = Vec3(0.1f, -0.2f, 0.02f);
  p.direction = Vec3(0.0f, 1.0f, 0.0f);
  p.distance = 0.12f;
  p.object = 3;
  const json j = to_json(p);
  CHECK(j.at("end")[1].get<float>() == Approx(-0.08f));
  const Push q = push_from_json(j);
  CHECK(q.start == p.start);
  CHECK(q.direction == p.direction);
  CHECK(q.distance == p.distance);
  CHECK(q.object == 3);
  json bad = j;
  bad["direction"] = json::array({0.0, 0.0, 1.0});
  CHECK_THROWS_AS(push_from_json(bad), Error);
}
