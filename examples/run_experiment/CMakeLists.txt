# run_experiment: the paper's evaluation sweep (Tables I-II, Fig. 7 and 9) in the Bullet world.
if(TARGET clutterest_bullet)
  add_executable(run_experiment main.cpp)
  target_include_directories(run_experiment PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(run_experiment PRIVATE clutterest_bullet clutterest_app clutterest_dev)
  clutterest_glue(run_experiment)
endif()
