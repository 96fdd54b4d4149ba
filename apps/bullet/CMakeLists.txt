# clutterest_bullet: the Bullet adapter (BulletWorld: table, clutter, top-down camera, UR5 pusher).
# Bullet is found with CMake's own FindBullet module (no imported target on Debian).
find_package(Bullet REQUIRED)

add_library(clutterest_bullet STATIC
  src/bullet_world.cpp
  src/scene.cpp
  src/objects.cpp
  src/arm_geometry.cpp
  src/arm_motion.cpp
  src/camera.cpp
  src/ur5_arm.cpp
  src/ur5_reach.cpp)
target_include_directories(clutterest_bullet PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(clutterest_bullet SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_link_libraries(clutterest_bullet
  PUBLIC clutterest::clutterest clutterest_app ${BULLET_LIBRARIES}
  PRIVATE clutterest_dev)
clutterest_unity(clutterest_bullet)
target_compile_features(clutterest_bullet PUBLIC cxx_std_20)
clutterest_glue(clutterest_bullet)
