# One Catch2 executable per test file: tests/<module>/<header>_test.cpp.
# Files under tests/pcl, tests/fcl and tests/bullet link the matching adapter.
find_package(Catch2 2 REQUIRED)
include(Catch)

file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src IN LISTS test_sources)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${src})
  get_filename_component(dir ${rel} DIRECTORY)
  get_filename_component(stem ${rel} NAME_WE)
  string(REPLACE "/" "_" module "${dir}")
  set(name test_${module}_${stem})
  set(libs clutterest::clutterest)
  if(dir MATCHES "^pcl")
    if(NOT TARGET clutterest::pcl)
      continue()
    endif()
    set(libs clutterest::pcl)
  elseif(dir MATCHES "^fcl")
    if(NOT TARGET clutterest::fcl)
      continue()
    endif()
    set(libs clutterest::fcl)
  elseif(dir MATCHES "^(bullet|programs)")
    if(NOT TARGET clutterest_bullet)
      continue()
    endif()
    set(libs clutterest_bullet)
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${libs} clutterest_dev Catch2::Catch2WithMain)
  target_compile_definitions(${name} PRIVATE
    CLUTTEREST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CLUTTEREST_BINARY_DIR="${PROJECT_BINARY_DIR}")
  catch_discover_tests(${name} TEST_PREFIX "${module}/${stem}: " DISCOVERY_TIMEOUT 60)
endforeach()

# Every public header compiles on its own.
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
  add_library(header_check_core OBJECT ${core_tus})
  target_link_libraries(header_check_core PRIVATE clutterest::clutterest clutterest_dev)
  if(pcl_tus AND TARGET clutterest::pcl)
    add_library(header_check_pcl OBJECT ${pcl_tus})
    target_link_libraries(header_check_pcl PRIVATE clutterest::pcl clutterest_dev)
  endif()
  if(fcl_tus AND TARGET clutterest::fcl)
    add_library(header_check_fcl OBJECT ${fcl_tus})
    target_link_libraries(header_check_fcl PRIVATE clutterest::fcl clutterest_dev)
  endif()
endif()

# Consumer test: install into a temporary prefix, then build and run a separate project that
# uses find_package(clutterest ... COMPONENTS pcl).
if(TARGET clutterest::pcl)
  add_test(NAME consumer_find_package
    COMMAND ${CMAKE_COMMAND}
      -DBINARY_DIR=${PROJECT_BINARY_DIR}
      -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
      -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
  set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 600 LABELS consumer)
endif()
