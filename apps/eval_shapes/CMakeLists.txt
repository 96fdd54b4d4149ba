add_executable(eval_shapes main.cpp held_out.cpp occluded.cpp calibration.cpp)
target_link_libraries(eval_shapes PRIVATE clutterest_bullet clutterest_app clutterest_dev)
clutterest_unity(eval_shapes)
