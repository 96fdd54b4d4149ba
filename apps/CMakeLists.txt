# Every folder under apps/ with a CMakeLists.txt is one program or program library.
# Shared program code (common/) and the Bullet adapter (bullet/) come first: programs link them.
foreach(first common bullet)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${first}/CMakeLists.txt)
    add_subdirectory(${first})
  endif()
endforeach()
file(GLOB app_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT app_dirs)
foreach(d IN LISTS app_dirs)
  get_filename_component(name ${d} NAME)
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt AND NOT name MATCHES "^(common|bullet)$")
    add_subdirectory(${name})
  endif()
endforeach()

# The programs and what they read at run time, under the install prefix: bin/<program>,
# share/clutterest/plots (run_experiment's gnuplot scripts); the model is installed by the top
# level. The programs look for both relative to their own bin/ (clutterest_app/default_model.hpp).
if(CLUTTEREST_INSTALL_PROGRAMS)
  foreach(program ur5_push_loop run_experiment train_model estimate_cloud eval_shapes eval_segmentation plan_push
                  bullet_scene)
    if(TARGET ${program})
      install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT programs)
    endif()
  endforeach()
  if(TARGET run_experiment)
    install(DIRECTORY run_experiment/plots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/clutterest/plots
            COMPONENT programs FILES_MATCHING PATTERN "*.gp")
  endif()
endif()
