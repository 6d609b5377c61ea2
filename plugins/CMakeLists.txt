include(SensorflowPlugin)
# One folder per block family, each building one plugin library (and any private helper library).
file(GLOB plugin_families LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} *)
list(SORT plugin_families)
foreach(family IN LISTS plugin_families)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${family} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${family}/CMakeLists.txt
     AND NOT ${family} IN_LIST SENSORFLOW_EXCLUDE_FOLDERS)
    add_subdirectory(${family})
  endif()
endforeach()
