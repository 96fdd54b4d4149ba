# One Catch2 executable per module folder: tests/<module>/*_test.cpp -> test_<module>. Every test
# case is still its own ctest entry named "<module>/<file>: <test case>", so `ctest -R` and the
# per-case report work as with one executable per file (Catch2's --filenames-as-tags selects a
# file's cases at discovery). Modules under tests/pcl, fcl, app, bullet and programs link the
# matching adapter.
find_package(Catch2 2 REQUIRED)
include(Catch)

# Build paths for the tests, in a generated header (not -D flags: the flags stay the same in every
# clone, so ccache and the shared precompiled header keep working).
configure_file(test_paths.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/clutterest_test/paths.hpp @ONLY)

# Test files that keep their own translation unit in a unity build (file-local helpers or
# using-directives that would clash with a neighbour's).
# registration_test.cpp: PCL's GICP lands 0.8 degrees from the truth when Eigen is included the
# way PCL's headers include it, 1.6 degrees with Eigen precompiled first (the 1-degree bound of its
# tracking test is a measured property of that build; the ASan build skips it for the same reason).
set(CLUTTEREST_PCH_SKIP_registration_test.cpp ON)
set(unity_alone layering_test.cpp choice_test.cpp kdtree_test.cpp io_test.cpp ur5_push_loop_test.cpp registration_test.cpp)

file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT test_dirs)
foreach(dir IN LISTS test_dirs)
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(module ${dir} NAME)
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  if(NOT sources)
    continue()
  endif()
  set(libs clutterest::clutterest)
  set(flavour test_core)
  if(module STREQUAL "pcl")
    if(NOT TARGET clutterest::pcl)
      continue()
    endif()
    set(libs clutterest::pcl)
    set(flavour test_pcl)
  elseif(module STREQUAL "fcl")
    if(NOT TARGET clutterest::fcl)
      continue()
    endif()
    set(libs clutterest::fcl)
    set(flavour test_fcl)
  elseif(module STREQUAL "app")
    if(NOT TARGET clutterest_app)
      continue()
    endif()
    set(libs clutterest_app)
    set(flavour test_pcl)  # clutterest_app links PCL: the same flags, so the same precompiled header
  elseif(module STREQUAL "examples")  # runs the numbered examples (examples/NN_*)
    if(NOT TARGET complete_a_cloud)
      continue()
    endif()
    set(libs clutterest::pcl)
    set(flavour test_pcl)
  elseif(module MATCHES "^(bullet|programs)$")
    if(NOT TARGET clutterest_bullet)
      continue()
    endif()
    set(libs clutterest_bullet)
    if(module STREQUAL "programs" AND TARGET clutterest_experiment)
      list(APPEND libs clutterest_experiment)  # run_experiment's sweep and report (apps/run_experiment)
    endif()
    set(flavour test_pcl)  # through clutterest_app: PCL's flags, the PCL tests' precompiled header
  endif()
  set(name test_${module})
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${libs} clutterest_dev Catch2::Catch2WithMain)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  clutterest_pch(${name} ${flavour})
  if(module STREQUAL "examples")
    add_dependencies(${name} complete_a_cloud custom_strategy custom_fusion custom_implicit)
  endif()
  if(NOT module STREQUAL "pcl")  # its GICP tracking bound is a measurement of the -O3 build
    clutterest_glue(${name})
  endif()
  if(CLUTTEREST_UNITY)
    # Files of a module share their headers: a batch parses and instantiates them once.
    # Files whose file-local helpers clash with a neighbour's compile on their own.
    set(alone_here)
    foreach(alone IN LISTS unity_alone)
      if(EXISTS ${dir}/${alone})
        list(APPEND alone_here ${dir}/${alone})
        set_source_files_properties(${dir}/${alone} PROPERTIES SKIP_PRECOMPILE_HEADERS "${CLUTTEREST_PCH_SKIP_${alone}}")
      endif()
    endforeach()
    clutterest_unity(${name} BATCH ${CLUTTEREST_UNITY_BATCH} ALONE ${alone_here})
  endif()
  foreach(src IN LISTS sources)
    get_filename_component(stem ${src} NAME_WE)
    catch_discover_tests(${name} TEST_SPEC "-#;[#${stem}]" TEST_PREFIX "${module}/${stem}: "
      DISCOVERY_TIMEOUT 60)
  endforeach()
endforeach()

# The episode viewer in a real browser (tests/browser/viewer_browser.cpp): headless Chromium with
# software WebGL; skipped, with the reason printed, where no Chromium is installed (exit 77).
if(TARGET clutterest_app)
  add_executable(viewer_browser browser/viewer_browser.cpp)
  target_link_libraries(viewer_browser PRIVATE clutterest_app clutterest_dev)
  target_include_directories(viewer_browser PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/app)
  add_test(NAME browser/viewer COMMAND viewer_browser ${CMAKE_CURRENT_BINARY_DIR}/viewer_browser_work)
  set_tests_properties(browser/viewer PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  if(TARGET ur5_push_loop)  # the main job's own page (a three-push run of the demo scene)
    add_test(NAME browser/demo_viewer
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/programs/demo_viewer_test.sh $<TARGET_FILE:ur5_push_loop>
        $<TARGET_FILE:viewer_browser> ${CMAKE_CURRENT_BINARY_DIR}/test_scratch/demo_viewer)
    set_tests_properties(browser/demo_viewer PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 COST 16)
  endif()
endif()

# Every public header compiles on its own. Its precompiled header is Eigen alone
# (cmake/pch/eigen_only.hpp): every core header reaches Eigen through core/types.hpp anyway.
if(CLUTTEREST_HEADER_CHECK)
  file(GLOB_RECURSE public_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/clutterest/*.hpp)
  set(core_tus)
  set(pcl_tus)
  set(fcl_tus)
  foreach(h IN LISTS public_headers)
    file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR}/include ${h})
    string(REGEX REPLACE "[/.]" "_" tu_name ${rel})
    set(tu ${CMAKE_CURRENT_BINARY_DIR}/header_check/${tu_name}.cpp)
    file(CONFIGURE OUTPUT ${tu} CONTENT "#include \"${rel}\"\n#include \"${rel}\"\n")
    if(rel MATCHES "^clutterest/pcl/")
      list(APPEND pcl_tus ${tu})
    elseif(rel MATCHES "^clutterest/fcl/")
      list(APPEND fcl_tus ${tu})
    else()
      list(APPEND core_tus ${tu})
    endif()
  endforeach()
  # Not part of `all` (scripts/run-tests): `.ci/run` builds the `header_check` target.
  add_custom_target(header_check)
  add_library(header_check_core OBJECT EXCLUDE_FROM_ALL ${core_tus})
  add_dependencies(header_check header_check_core)
  target_link_libraries(header_check_core PRIVATE clutterest::clutterest clutterest_warnings)
  clutterest_pch(header_check_core header_check)
  if(pcl_tus AND TARGET clutterest::pcl)
    add_library(header_check_pcl OBJECT EXCLUDE_FROM_ALL ${pcl_tus})
    add_dependencies(header_check header_check_pcl)
    target_link_libraries(header_check_pcl PRIVATE clutterest::pcl clutterest_warnings)
    clutterest_pch(header_check_pcl header_check_pcl)
  endif()
  if(fcl_tus AND TARGET clutterest::fcl)
    add_library(header_check_fcl OBJECT EXCLUDE_FROM_ALL ${fcl_tus})
    add_dependencies(header_check header_check_fcl)
    target_link_libraries(header_check_fcl PRIVATE clutterest::fcl clutterest_warnings)
    clutterest_pch(header_check_fcl header_check_fcl)
  endif()
endif()

# Consumer test: install into a temporary prefix, then build and run a separate project that
# uses find_package(clutterest ... COMPONENTS pcl), and the numbered examples built the same way.
if(TARGET clutterest::pcl)
  add_test(NAME consumer_find_package
    COMMAND ${CMAKE_COMMAND}
      -DBINARY_DIR=${PROJECT_BINARY_DIR}
      -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
      -DEXAMPLES_DIR=${PROJECT_SOURCE_DIR}/examples
      -DLAUNCHER=${CLUTTEREST_CCACHE_PROGRAM}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
  # COST: ctest -j starts the costliest tests first; without it this one, declared last, ran alone
  # at the end of a fresh clone's suite (89 s of the suite's 152 s wall time, 2026-12-24).
  set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 900 LABELS consumer COST 90)
endif()

# Program tests run as scripts (tests/programs/*_test.sh), named like the Catch2 ones.
# sweep-slurm: the generated array tasks and merge run here equal the unsharded sweep.
if(TARGET run_experiment)
  add_test(NAME "programs/sweep_slurm_test:array tasks and merge equal the unsharded run"
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/programs/sweep_slurm_test.sh ${PROJECT_SOURCE_DIR}
      $<TARGET_FILE:run_experiment> ${CMAKE_CURRENT_BINARY_DIR}/test_scratch/sweep_slurm)
  set_tests_properties("programs/sweep_slurm_test:array tasks and merge equal the unsharded run"
    PROPERTIES TIMEOUT 900 LABELS programs COST 10)
endif()
# scripts/fit-point-calibration's table on a CSV of known rates, both monotone rules.
add_test(NAME "programs/fit_point_calibration_test:the fitted rates of a CSV of known rates"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/programs/fit_point_calibration_test.sh ${PROJECT_SOURCE_DIR}
    ${CMAKE_CURRENT_BINARY_DIR}/test_scratch/fit_point_calibration)
set_tests_properties("programs/fit_point_calibration_test:the fitted rates of a CSV of known rates"
  PROPERTIES TIMEOUT 120 LABELS programs)
# scripts/fit-scale-calibration's table on a JSON of known rates.
add_test(NAME "programs/fit_scale_calibration_test:the fitted rates of a JSON of known rates"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/programs/fit_scale_calibration_test.sh ${PROJECT_SOURCE_DIR}
    ${CMAKE_CURRENT_BINARY_DIR}/test_scratch/fit_scale_calibration)
set_tests_properties("programs/fit_scale_calibration_test:the fitted rates of a JSON of known rates"
  PROPERTIES TIMEOUT 120 LABELS programs)
# The programs installed into a scratch prefix run from it alone (needs the whole build: it installs everything).
if(CLUTTEREST_INSTALL_PROGRAMS AND TARGET ur5_push_loop AND TARGET run_experiment)
  add_test(NAME "programs/install_prefix_test:the installed programs use the prefix's model and scripts"
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/programs/install_prefix_test.sh ${PROJECT_BINARY_DIR}
      ${CMAKE_CURRENT_BINARY_DIR}/test_scratch/install_prefix ${CMAKE_COMMAND})
  set_tests_properties("programs/install_prefix_test:the installed programs use the prefix's model and scripts"
    PROPERTIES TIMEOUT 900 LABELS programs)
endif()
