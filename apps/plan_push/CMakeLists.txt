# plan_push needs the FCL adapter (collision-checked pushes); with the Bullet adapter it also checks
# the simulated UR5's reach (--arm ur5).
if(TARGET clutterest::fcl)
  add_executable(plan_push main.cpp inputs.cpp)
  target_link_libraries(plan_push PRIVATE clutterest_app clutterest::fcl clutterest_dev)
  clutterest_unity(plan_push)
  if(TARGET clutterest_bullet)
    target_link_libraries(plan_push PRIVATE clutterest_bullet)
  endif()
  clutterest_glue(plan_push)
endif()
