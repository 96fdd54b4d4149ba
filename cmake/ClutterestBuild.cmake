# Build speed for our own targets (tests, programs, benchmarks); nothing here is installed or
# exported, so users of the package see none of it.
#
#   ccache: used as the compiler launcher when installed (CLUTTEREST_CCACHE). Paths are made
#     relative to the source tree (base_dir), so a second clone (CI after a local build) hits the
#     same cache; the sloppiness settings are the ones ccache needs for precompiled headers.
#   clutterest_pch(target flavour): precompiled headers (CLUTTEREST_PCH). One target per flavour
#     compiles cmake/pch/<parts>.hpp once; every later target of that flavour reuses it
#     (REUSE_FROM needs the same compile options and definitions, which our targets of one flavour
#     share: build paths live in generated headers, not in -D flags).

option(CLUTTEREST_CCACHE "Use ccache as the compiler launcher when it is installed" ${PROJECT_IS_TOP_LEVEL})
option(CLUTTEREST_PCH "Precompile the heavy third-party headers of tests, benchmarks and the header check" ON)
option(CLUTTEREST_UNITY "Compile the test files of one module, and the sources of one program or program library, in batches (unity build)" ON)
set(CLUTTEREST_UNITY_BATCH 8 CACHE STRING "Test files per unity batch")

if(CLUTTEREST_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(CLUTTEREST_CCACHE_PROGRAM ccache)
  if(CLUTTEREST_CCACHE_PROGRAM)
    set(launcher ${CMAKE_COMMAND} -E env
      CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
      CCACHE_NOHASHDIR=1
      ${CLUTTEREST_CCACHE_PROGRAM})
    set(CMAKE_C_COMPILER_LAUNCHER ${launcher})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${launcher})
    message(STATUS "clutterest: compiling through ${CLUTTEREST_CCACHE_PROGRAM}")
  endif()
endif()

set(clutterest_pch_dir ${PROJECT_SOURCE_DIR}/cmake/pch)
# flavour -> parts of cmake/pch, in include order
# Measured (docs/architecture.md, "Build"): a GCC precompiled header costs ~2 s to load per
# 100 MB, so only headers nearly every unit of a flavour parses go in (CLI11, nlohmann-json and
# PCL stay out: most units never include them).
set(clutterest_pch_parts_test_core std eigen catch)
set(clutterest_pch_parts_test_pcl std eigen catch)
set(clutterest_pch_parts_test_fcl std fcl eigen catch)
set(clutterest_pch_parts_test_app std eigen catch)
set(clutterest_pch_parts_test_bullet std eigen catch)
set(clutterest_pch_parts_header_check eigen_only)
set(clutterest_pch_parts_header_check_pcl eigen_only)
set(clutterest_pch_parts_header_check_fcl eigen_only)
set(clutterest_pch_parts_bench std eigen)
set(clutterest_pch_parts_bench_pcl std eigen)

function(clutterest_pch target flavour)
  if(NOT CLUTTEREST_PCH)
    return()
  endif()
  if(NOT DEFINED clutterest_pch_parts_${flavour})
    message(FATAL_ERROR "clutterest_pch: unknown flavour '${flavour}'")
  endif()
  get_property(owner GLOBAL PROPERTY clutterest_pch_owner_${flavour})
  if(owner)
    target_precompile_headers(${target} REUSE_FROM ${owner})
  else()
    set(files)
    foreach(part IN LISTS clutterest_pch_parts_${flavour})
      list(APPEND files ${clutterest_pch_dir}/${part}.hpp)
    endforeach()
    target_precompile_headers(${target} PRIVATE ${files})
    set_property(GLOBAL PROPERTY clutterest_pch_owner_${flavour} ${target})
  endif()
  # A precompiled header that does not match is ignored silently by GCC; say so instead.
  target_compile_options(${target} PRIVATE -Winvalid-pch -Wno-error=invalid-pch)
endfunction()

# -O2 instead of -O3 (Release) for our targets whose speed is not what we measure: the tests and
# the programs' glue. Measured: the largest program unit compiles in 77 s of CPU at -O2 against
# 117 s at -O3. The hot paths keep -O3: the estimators every program runs (clutterest_app), the
# trainer and the evaluation (train_model, eval_shapes), the benchmarks.
option(CLUTTEREST_GLUE_O2 "Compile tests and program glue at -O2 in Release builds" ON)
function(clutterest_glue target)
  if(CLUTTEREST_GLUE_O2)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release>:-O2>)
  endif()
endfunction()

# The sources of one program or program library in one unit (or batches of BATCH): they share
# the heavy headers (the estimators, PCL, FCL, Bullet, JSON), which one unit parses and whose
# inline functions and templates it compiles once. Names local to a source (anonymous namespaces)
# must then differ between the sources of a target; ALONE sources keep their own unit.
function(clutterest_unity target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "BATCH" "ALONE")
  if(NOT CLUTTEREST_UNITY)
    return()
  endif()
  if(NOT DEFINED arg_BATCH)
    set(arg_BATCH 0)
  endif()
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${arg_BATCH})
  if(arg_ALONE)
    set_source_files_properties(${arg_ALONE} TARGET_DIRECTORY ${target} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endif()
endfunction()
