# ur5_push_loop: the main demo (README command 1) - Bullet world, UR5 pusher, FCL-checked pushes.
if(TARGET clutterest_bullet AND TARGET clutterest::fcl)
  add_executable(ur5_push_loop main.cpp report.cpp)
  target_link_libraries(ur5_push_loop PRIVATE clutterest_bullet clutterest_app clutterest::fcl clutterest_dev)
  clutterest_unity(ur5_push_loop)
  clutterest_glue(ur5_push_loop)
endif()
