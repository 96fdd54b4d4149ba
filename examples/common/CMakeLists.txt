# clutterest_app: code shared by our programs (not installed): image/PNG, JSON, command line,
# atomic file writing, OBJ loading. Third-party libraries used by programs live here, never in
# the core headers.
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_path(STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)

add_library(clutterest_app INTERFACE)
target_include_directories(clutterest_app INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(clutterest_app SYSTEM INTERFACE ${STB_INCLUDE_DIR})
target_link_libraries(clutterest_app INTERFACE clutterest::clutterest clutterest::pcl
  nlohmann_json::nlohmann_json CLI11::CLI11 tinyobjloader::tinyobjloader)
target_compile_definitions(clutterest_app INTERFACE
  CLUTTEREST_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/models/default.clt")
