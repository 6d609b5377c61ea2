find_package(benchmark QUIET)
file(GLOB bench_groups LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} *)
list(SORT bench_groups)
foreach(group IN LISTS bench_groups)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${group} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${group}/CMakeLists.txt
     AND NOT ${group} IN_LIST SENSORFLOW_EXCLUDE_FOLDERS)
    add_subdirectory(${group})
  endif()
endforeach()
