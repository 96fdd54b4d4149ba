# run_experiment: the paper's evaluation sweep (Tables I-II, Fig. 7 and 9) in the Bullet world.
# clutterest_experiment (a static library, not installed): the sweep, its episodes and the report,
# compiled once for the program and its test (tests/programs/run_experiment_test.cpp). The figures'
# gnuplot scripts (plots/) are read at run time: installed under <prefix>/share/clutterest/plots
# (apps/CMakeLists.txt), found as clutterest_app/default_model.hpp says.
if(TARGET clutterest_bullet)
  add_library(clutterest_experiment STATIC
    src/names.cpp src/episode.cpp src/episode_file.cpp src/sweep.cpp src/run_sweep.cpp
    src/sweep_data.cpp src/aggregate.cpp src/results.cpp src/tables.cpp src/plots.cpp src/report.cpp src/confirm.cpp src/advantage.cpp src/dose.cpp)
  target_include_directories(clutterest_experiment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(clutterest_experiment PUBLIC clutterest_bullet clutterest_app PRIVATE clutterest_dev)
  clutterest_unity(clutterest_experiment)
  clutterest_glue(clutterest_experiment)

  add_executable(run_experiment main.cpp)
  target_link_libraries(run_experiment PRIVATE clutterest_experiment clutterest_dev)
  clutterest_glue(run_experiment)
endif()
