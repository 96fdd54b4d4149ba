cmake_minimum_required(VERSION 3.25)
project(clutterest VERSION 0.1.0 LANGUAGES C CXX)  # C: PCL's I/O pulls VTK, whose MPI lookup needs it

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(CLUTTEREST_BUILD_TESTS "Build the Catch2 tests" ${PROJECT_IS_TOP_LEVEL})
option(CLUTTEREST_BUILD_EXAMPLES "Build the examples, the Bullet adapter and the programs" ${PROJECT_IS_TOP_LEVEL})
option(CLUTTEREST_BUILD_BENCHMARKS "Build the Google Benchmark microbenchmarks" ${PROJECT_IS_TOP_LEVEL})
option(CLUTTEREST_WITH_PCL "Provide the clutterest::pcl adapter target" ON)
option(CLUTTEREST_WITH_FCL "Provide the clutterest::fcl adapter target" ON)
option(CLUTTEREST_NATIVE "Compile our own tests, examples and benchmarks for this machine's instruction set (-march=native); installed headers impose nothing" ${PROJECT_IS_TOP_LEVEL})
option(CLUTTEREST_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang)" OFF)
option(CLUTTEREST_INSTALL_PROGRAMS "Install the programs that build (bin/) and their data (share/clutterest)" ON)
option(CLUTTEREST_HEADER_CHECK "Compile every public header on its own (one TU per header)" ${PROJECT_IS_TOP_LEVEL})

include(cmake/ClutterestBuild.cmake)  # ccache + precompiled headers for our own targets

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)

# ---- core: header-only, Eigen (+ header-only nanoflann) --------------------------------------
add_library(clutterest INTERFACE)
add_library(clutterest::clutterest ALIAS clutterest)
target_include_directories(clutterest INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(clutterest INTERFACE cxx_std_20)
target_link_libraries(clutterest INTERFACE Eigen3::Eigen nanoflann::nanoflann)
set(clutterest_targets clutterest)

# ---- adapters ---------------------------------------------------------------------------------
if(CLUTTEREST_WITH_PCL)
  find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search io registration features sample_consensus segmentation)
  add_library(clutterest_pcl INTERFACE)
  add_library(clutterest::pcl ALIAS clutterest_pcl)
  set_target_properties(clutterest_pcl PROPERTIES EXPORT_NAME pcl)
  target_link_libraries(clutterest_pcl INTERFACE clutterest pcl_common pcl_kdtree pcl_search pcl_io pcl_registration
    pcl_features pcl_sample_consensus pcl_segmentation)
  list(APPEND clutterest_targets clutterest_pcl)
endif()
if(CLUTTEREST_WITH_FCL)
  find_package(fcl 0.7 REQUIRED)
  add_library(clutterest_fcl INTERFACE)
  add_library(clutterest::fcl ALIAS clutterest_fcl)
  set_target_properties(clutterest_fcl PROPERTIES EXPORT_NAME fcl)
  target_link_libraries(clutterest_fcl INTERFACE clutterest fcl)
  list(APPEND clutterest_targets clutterest_fcl)
endif()

# ---- flags for our own code only (never exported) ---------------------------------------------
add_library(clutterest_dev INTERFACE)
# GCC 12 with AVX-512 reports false (maybe-)uninitialized and array-bounds warnings inside
# Eigen's packet code (ptranspose, _mm512_undefined_ps, Umeyama's 3-vector loads, reached from
# our nn/ headers, PCL's registration and FCL), and GCC 12's own AVX-512 intrinsics start from a
# self-initialised _mm512_undefined_ps() that -Wuninitialized reports once inlined (our SIMD
# kernel). They are raised at inlining time, wherever Eigen was first included, so they are
# handled here, for every unit, and never by pragmas in headers: any include order works.
target_compile_options(clutterest_dev INTERFACE -Wall -Wextra -Werror
  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>
  "$<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-uninitialized;-Wno-array-bounds>")
if(CLUTTEREST_NATIVE)
  target_compile_options(clutterest_dev INTERFACE -march=native)
endif()
# The same flags without separate compilation: the header check (every header header-only) and
# the separately compiled definitions themselves.
add_library(clutterest_warnings INTERFACE)
target_compile_options(clutterest_warnings INTERFACE $<TARGET_PROPERTY:clutterest_dev,INTERFACE_COMPILE_OPTIONS>)

# Separate compilation for our own targets (include/clutterest/core/config.hpp): the functions
# marked CLUTTEREST_INLINE are compiled once, in clutterest_compiled, instead of in every unit
# that includes their header. Installed headers stay header-only; users see none of this.
option(CLUTTEREST_SEPARATE_COMPILATION "Compile the core's CLUTTEREST_INLINE functions once for our own targets" ON)
if(CLUTTEREST_SEPARATE_COMPILATION AND CLUTTEREST_BUILD_FUZZERS)
  # The fuzzers compile the core header-only, instrumented; programs' libraries they link must too.
  message(FATAL_ERROR "CLUTTEREST_BUILD_FUZZERS needs -DCLUTTEREST_SEPARATE_COMPILATION=OFF (the `fuzz` preset sets it)")
endif()
if(CLUTTEREST_SEPARATE_COMPILATION)
  # Every header that marks a function, included by one generated unit (paths relative to
  # include/, so every clone compiles the same text).
  file(GLOB_RECURSE marked_headers RELATIVE ${PROJECT_SOURCE_DIR}/include CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/include/clutterest/*.hpp)
  set(definitions "// generated: the definitions of every CLUTTEREST_INLINE function\n")
  foreach(h IN LISTS marked_headers)
    if(h MATCHES "^clutterest/(pcl|fcl)/")
      continue()  # adapters: none marked, and the core library needs neither PCL nor FCL
    endif()
    file(STRINGS ${PROJECT_SOURCE_DIR}/include/${h} marked REGEX "^CLUTTEREST_INLINE ")
    if(marked)
      string(APPEND definitions "#include \"${h}\"\n")
    endif()
  endforeach()
  file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/clutterest_compiled/definitions.cpp CONTENT "${definitions}" @ONLY)
  add_library(clutterest_compiled STATIC ${PROJECT_BINARY_DIR}/clutterest_compiled/definitions.cpp)
  target_compile_definitions(clutterest_compiled PRIVATE CLUTTEREST_SOURCE)
  target_link_libraries(clutterest_compiled PUBLIC clutterest PRIVATE clutterest_warnings)
  target_compile_definitions(clutterest_dev INTERFACE CLUTTEREST_SEPARATE_COMPILATION)
  target_link_libraries(clutterest_dev INTERFACE clutterest_compiled)
endif()

# ---- install + export -------------------------------------------------------------------------
install(DIRECTORY include/clutterest DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ${clutterest_targets} EXPORT clutterestTargets)
set(clutterest_cmake_dir ${CMAKE_INSTALL_DATADIR}/cmake/clutterest)
install(EXPORT clutterestTargets NAMESPACE clutterest:: DESTINATION ${clutterest_cmake_dir})
configure_package_config_file(cmake/clutterestConfig.cmake.in
  ${PROJECT_BINARY_DIR}/clutterestConfig.cmake INSTALL_DESTINATION ${clutterest_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/clutterestConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/clutterestConfig.cmake
  ${PROJECT_BINARY_DIR}/clutterestConfigVersion.cmake DESTINATION ${clutterest_cmake_dir})
# The programs find it here relative to their bin/ (apps/common/include/clutterest_app/default_model.hpp).
install(FILES models/default.clt DESTINATION ${CMAKE_INSTALL_DATADIR}/clutterest/models OPTIONAL)

# ---- our programs -----------------------------------------------------------------------------
if(CLUTTEREST_BUILD_EXAMPLES)
  add_subdirectory(apps)      # the programs, their support library and the Bullet adapter
  add_subdirectory(examples)  # the numbered user examples
endif()
if(CLUTTEREST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CLUTTEREST_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(CLUTTEREST_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
