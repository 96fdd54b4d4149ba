#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "clutterest_app/obj_loader.hpp"

using namespace clutterest;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::path(CLUTTEREST_BINARY_DIR) / "test_obj_loader" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

// A 0.1 m cube from (0.2, 0.3, 0) to (0.3, 0.4, 0.1), six outward quads, with normals and
// texture coordinates that the loader ignores.
std::string cube_obj(const Eigen::Vector3f& lo, float s, bool inward = false, int first_index = 1) {
  std::ostringstream text;
  text << "# cube\nmtllib missing.mtl\no cube\n";
  for (int i = 0; i < 8; ++i) {
    text << "v " << lo.x() + ((i & 1) ? s : 0.0f) << " " << lo.y() + ((i & 2) ? s : 0.0f) << " "
         << lo.z() + ((i & 4) ? s : 0.0f) << "\n";
  }
  text << "vn 0 0 1\nvt 0 0\n";
  const int quads[6][4] = {{1, 3, 4, 2}, {5, 6, 8, 7}, {1, 2, 6, 5}, {3, 7, 8, 4}, {1, 5, 7, 3}, {2, 4, 8, 6}};
  for (const auto& q : quads) {
    int idx[4] = {q[0], q[1], q[2], q[3]};
    if (inward) std::swap(idx[1], idx[3]);
    text << "f";
    for (int i : idx) text << " " << i + first_index - 1;
    text << "\n";
  }
  return text.str();
}

}  // namespace

TEST_CASE("load_obj: a cube gives the known counts, volume, mass, centring and hull part") {
  const fs::path dir = temp_dir("cube");
  write(dir / "cube.obj", cube_obj(Eigen::Vector3f(0.2f, 0.3f, 0.0f), 0.1f));
  const ObjectModel o = load_obj((dir / "cube.obj").string(), 800.0f);
  CHECK(o.name == "cube");
  CHECK(o.category == "external");
  CHECK(o.mesh.num_vertices() == 8);
  CHECK(o.mesh.num_faces() == 12);
  CHECK(is_watertight(o.mesh));
  CHECK(signed_volume(o.mesh) == Approx(1e-3).epsilon(1e-4));
  CHECK(o.mass == Approx(0.8f).epsilon(1e-4));
  CHECK(bounds(o.mesh).center().norm() < 1e-6f);
  CHECK((bounds(o.mesh).sizes() - Vec3::Constant(0.1f)).norm() < 1e-6f);
  CHECK_FALSE(o.concave);
  REQUIRE(o.convex_parts.size() == 1);
  CHECK(signed_volume(o.convex_parts[0]) == Approx(1e-3).epsilon(1e-4));
  CHECK(bounds(o.convex_parts[0]).center().norm() < 1e-6f);
}

TEST_CASE("load_obj: inward faces are flipped, open meshes take the hull volume") {
  const fs::path dir = temp_dir("flip");
  write(dir / "inward.obj", cube_obj(Eigen::Vector3f::Zero(), 0.1f, true));
  const ObjectModel in = load_obj((dir / "inward.obj").string());
  CHECK(signed_volume(in.mesh) == Approx(1e-3).epsilon(1e-4));
  CHECK(in.mass == Approx(0.5f).epsilon(1e-4));
  std::string open = cube_obj(Eigen::Vector3f::Zero(), 0.1f);
  open.resize(open.rfind("f "));  // drop the last face
  write(dir / "open.obj", open);
  const ObjectModel o = load_obj((dir / "open.obj").string());
  CHECK(o.mesh.num_faces() == 10);
  CHECK_FALSE(is_watertight(o.mesh));
  CHECK(o.mass == Approx(0.5f).epsilon(1e-4));  // hull volume
}

TEST_CASE("load_obj: part files become the convex parts, load_object_directory skips them") {
  const fs::path dir = temp_dir("parts");
  // Two cubes side by side (two closed shells in one file), with one part file per cube.
  write(dir / "ell.obj",
        cube_obj(Eigen::Vector3f::Zero(), 0.1f) + cube_obj(Eigen::Vector3f(0.1f, 0, 0), 0.1f, false, 9));
  write(dir / "ell_part0.obj", cube_obj(Eigen::Vector3f::Zero(), 0.1f));
  write(dir / "ell_part1.obj", cube_obj(Eigen::Vector3f(0.1f, 0, 0), 0.1f));
  write(dir / "box.obj", cube_obj(Eigen::Vector3f::Zero(), 0.05f));
  write(dir / "notes.txt", "not an object");
  const auto objects = load_object_directory(dir.string());
  REQUIRE(objects.size() == 2);
  CHECK(objects[0].name == "box");
  CHECK(objects[1].name == "ell");
  const ObjectModel& ell = objects[1];
  REQUIRE(ell.convex_parts.size() == 2);
  // Parts move with the re-centred mesh: the first spans x in [-0.1, 0].
  CHECK(bounds(ell.convex_parts[0]).min().x() == Approx(-0.1f).margin(1e-6));
  CHECK(bounds(ell.convex_parts[1]).max().x() == Approx(0.1f).margin(1e-6));
}

TEST_CASE("load_obj: missing, empty and malformed files throw naming the file") {
  const fs::path dir = temp_dir("bad");
  CHECK_THROWS_WITH(load_obj((dir / "nothing.obj").string()),
                    Catch::Contains("nothing.obj") && Catch::Contains("no such file"));
  write(dir / "empty.obj", "");
  CHECK_THROWS_WITH(load_obj((dir / "empty.obj").string()),
                    Catch::Contains("empty.obj") && Catch::Contains("no faces"));
  write(dir / "points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  CHECK_THROWS_WITH(load_obj((dir / "points.obj").string()),
                    Catch::Contains("points.obj") && Catch::Contains("no faces"));
  write(dir / "index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  CHECK_THROWS_WITH(load_obj((dir / "index.obj").string()), Catch::Contains("index.obj"));
  write(dir / "flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4\nf 1 4 3\n");
  CHECK_THROWS_WITH(load_obj((dir / "flat.obj").string()), Catch::Contains("flat.obj"));
  write(dir / "inf.obj", "v 1e400 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n");
  CHECK_THROWS_WITH(load_obj((dir / "inf.obj").string()), Catch::Contains("inf.obj") && Catch::Contains("infinite"));
  write(dir / "garbage.obj", "\x01\x02 this is not\nan obj file at all\n");
  CHECK_THROWS_WITH(load_obj((dir / "garbage.obj").string()), Catch::Contains("garbage.obj"));
  write(dir / "good.obj", cube_obj(Eigen::Vector3f::Zero(), 0.1f));
  write(dir / "good_part0.obj", "v 0 0 0\n");
  CHECK_THROWS_WITH(load_obj((dir / "good.obj").string()), Catch::Contains("good_part0.obj"));
  CHECK_THROWS_AS(load_obj((dir / "good.obj").string(), -1.0f), Error);
  CHECK_THROWS_WITH(load_object_directory((dir / "none").string()), Catch::Contains("not a directory"));
  const fs::path empty_dir = temp_dir("empty_dir");
  CHECK_THROWS_WITH(load_object_directory(empty_dir.string()), Catch::Contains("no .obj"));
}
