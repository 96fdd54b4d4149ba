# The numbered user examples (NN_name/): each builds in-tree here and, as a top-level project,
# against an installed clutterest (tests/consumer).
file(GLOB example_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/[0-9][0-9]_*)
list(SORT example_dirs)
foreach(d IN LISTS example_dirs)
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    get_filename_component(name ${d} NAME)
    add_subdirectory(${name})
  endif()
endforeach()
