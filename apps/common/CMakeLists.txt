# clutterest_app: code shared by our programs (not installed): image/PNG, JSON, command line,
# atomic file writing, OBJ loading. Third-party libraries used by programs live here, never in
# the core headers.
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_path(STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)

# A static library: what every program would otherwise compile again (the run-time choice of
# estimators, which instantiates the networks and the refiner) is compiled once, in src/.
add_library(clutterest_app STATIC src/depth_segmenter.cpp src/estimators.cpp src/png.cpp src/policies.cpp src/tracking.cpp
  src/viewer.cpp src/viewer_page.cpp)
target_include_directories(clutterest_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(clutterest_app SYSTEM PUBLIC ${STB_INCLUDE_DIR})
target_link_libraries(clutterest_app PUBLIC clutterest::clutterest clutterest::pcl clutterest::fcl
  nlohmann_json::nlohmann_json CLI11::CLI11 tinyobjloader::tinyobjloader PRIVATE clutterest_dev)
clutterest_unity(clutterest_app ALONE src/estimators.cpp)  # its policies live in an anonymous namespace
# The source tree's paths (the model, the plot scripts), in a generated header (not a -D flag, so every clone compiles
# with the same flags and the precompiled headers stay shared; the units that include it still differ per clone).
configure_file(build_paths.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/clutterest_app/build_paths.hpp @ONLY)
target_include_directories(clutterest_app PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
