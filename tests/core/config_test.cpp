#include "clutterest/core/config.hpp"

#include <catch2/catch.hpp>

#include <string>

#include "clutterest/geometry/convex_hull.hpp"
#include "clutterest/objects/catalogue.hpp"

#define CLUTTEREST_TEST_STR2(x) #x
#define CLUTTEREST_TEST_STR(x) CLUTTEREST_TEST_STR2(x)

// Our tests build with separate compilation (CMake's CLUTTEREST_SEPARATE_COMPILATION, on by default):
// the marked functions are declarations here and their definitions come from clutterest_compiled.
TEST_CASE("config: a separately compiled unit sees declarations only and links the compiled definitions", "[core]") {
#if defined(CLUTTEREST_SEPARATE_COMPILATION)
  STATIC_REQUIRE(CLUTTEREST_DEFINE == 0);
  CHECK(std::string(CLUTTEREST_TEST_STR(CLUTTEREST_INLINE)).empty());
#else
  STATIC_REQUIRE(CLUTTEREST_DEFINE == 1);
  CHECK(std::string(CLUTTEREST_TEST_STR(CLUTTEREST_INLINE)) == "inline");
#endif
  // Two marked functions, called through their declarations: the catalogue's 16 objects, and the
  // hull of a box's 8 corners (12 triangles).
  const auto objects = clutterest::ycb_catalogue();
  CHECK(objects.size() == 16);
  const clutterest::TriangleMesh box = clutterest::make_box(clutterest::Vec3(1.0f, 2.0f, 3.0f));
  const clutterest::TriangleMesh hull = clutterest::convex_hull(box.vertices);
  CHECK(hull.faces.cols() == 12);
}
