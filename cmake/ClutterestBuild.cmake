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
set(clutterest_pch_parts_test_pcl std eigen catch)  # also app/, bullet/, programs/, examples/: PCL's flags
set(clutterest_pch_parts_test_fcl std fcl eigen catch)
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
# Our own unity files instead of CMake's UNITY_BUILD, whose generated files #include every source
# by its absolute path: those differ between clones, so ccache could never reuse another clone's
# result. Ours include each source by its path relative to the generated file, which is the
# same in every clone whose build folder lies at the same place in it (build/<preset>).
function(clutterest_unity target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "BATCH" "ALONE")
  if(NOT CLUTTEREST_UNITY)
    return()
  endif()
  if(NOT DEFINED arg_BATCH OR arg_BATCH LESS 1)
    set(arg_BATCH 1000000)
  endif()
  get_target_property(sources ${target} SOURCES)
  get_target_property(source_dir ${target} SOURCE_DIR)
  get_target_property(binary_dir ${target} BINARY_DIR)
  set(alone)
  foreach(f IN LISTS arg_ALONE)
    get_filename_component(f ${f} ABSOLUTE BASE_DIR ${source_dir})
    list(APPEND alone ${f})
  endforeach()
  set(out_dir ${binary_dir}/clutterest_unity)
  set(merged)
  foreach(f IN LISTS sources)
    get_filename_component(f ${f} ABSOLUTE BASE_DIR ${source_dir})
    if(f MATCHES "\\.cpp$" AND NOT f IN_LIST alone)
      list(APPEND merged ${f})
    endif()
  endforeach()
  list(LENGTH merged n)
  if(n LESS 2)  # nothing to merge
    return()
  endif()
  set(units)
  set(first 0)
  while(first LESS n)
    math(EXPR last "${first} + ${arg_BATCH} - 1")
    if(last GREATER_EQUAL n)
      math(EXPR last "${n} - 1")
    endif()
    set(content "// generated by clutterest_unity\n")
    foreach(i RANGE ${first} ${last})
      list(GET merged ${i} f)
      file(RELATIVE_PATH rel ${out_dir} ${f})
      string(APPEND content "#include \"${rel}\"\n")
    endforeach()
    list(LENGTH units k)
    file(CONFIGURE OUTPUT ${out_dir}/${target}_${k}.cpp CONTENT "${content}" @ONLY)
    list(APPEND units ${out_dir}/${target}_${k}.cpp)
    math(EXPR first "${last} + 1")
  endwhile()
  set_source_files_properties(${merged} TARGET_DIRECTORY ${target} PROPERTIES HEADER_FILE_ONLY ON)
  target_sources(${target} PRIVATE ${units})
endfunction()
