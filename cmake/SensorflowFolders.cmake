# sensorflow_add_subfolders(): adds every subfolder holding a CMakeLists.txt, in name order, except
# those named in SENSORFLOW_EXCLUDE_FOLDERS. Plugin families, test groups and benchmark groups are
# picked up this way, so a new one needs no edit elsewhere.
function(sensorflow_add_subfolders)
  file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} *)
  list(SORT children)
  foreach(child IN LISTS children)
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child}
       AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt
       AND NOT child IN_LIST SENSORFLOW_EXCLUDE_FOLDERS)
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()
