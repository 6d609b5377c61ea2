# sensorflow_add_plugin(<name> SOURCES <files...> [LIBRARIES <targets...>])
#
# Builds one plugin library against the SDK. Hidden visibility keeps everything but the two
# registration aliases private, so plugins cannot clash with each other inside one process.
function(sensorflow_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_library(${name} MODULE ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE sensorflow::sdk ${ARG_LIBRARIES})
  set_target_properties(${name} PROPERTIES
    PREFIX "libsensorflow_"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(DEFINED SENSORFLOW_BUILD_PLUGIN_DIR)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SENSORFLOW_BUILD_PLUGIN_DIR})
  endif()
  if(COMMAND sensorflow_strict_warnings)
    sensorflow_strict_warnings(${name})
  endif()
  if(DEFINED SENSORFLOW_INSTALL_PLUGIN_DIR)
    install(TARGETS ${name} LIBRARY DESTINATION ${SENSORFLOW_INSTALL_PLUGIN_DIR})
  endif()
endfunction()
