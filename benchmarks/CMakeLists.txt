# One Google Benchmark executable per benchmarks/bench_*.cpp. Not part of `all` (the tests need none
# of them, and they were an eighth of the build's CPU): `--target benchmarks` builds them all, as
# `.ci/run` does, and `--target bench_<name>` one.
find_package(benchmark REQUIRED)
add_custom_target(benchmarks)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS bench_sources)
  get_filename_component(name ${src} NAME_WE)
  set(libs clutterest::clutterest)
  if(name MATCHES "_pcl$" AND TARGET clutterest::pcl)
    set(libs clutterest::pcl)
  elseif(name MATCHES "_bullet$" OR name STREQUAL "bench_segmentation")
    # A simulated scene (the whole loop; a frame to segment): needs the programs (apps/: Bullet adapter, estimators).
    if(NOT TARGET clutterest_bullet OR NOT TARGET clutterest_app)
      continue()
    endif()
    set(libs clutterest_bullet clutterest_app)
  endif()
  add_executable(${name} EXCLUDE_FROM_ALL ${src})
  add_dependencies(benchmarks ${name})
  target_link_libraries(${name} PRIVATE ${libs} clutterest_dev benchmark::benchmark)
  if(libs STREQUAL "clutterest::pcl")
    clutterest_pch(${name} bench_pcl)
  elseif(NOT libs MATCHES "clutterest_bullet")  # PCL's and Bullet's flags differ from the shared PCH's
    clutterest_pch(${name} bench)
  endif()
endforeach()
