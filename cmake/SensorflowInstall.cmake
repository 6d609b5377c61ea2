# Install rules for the SDK and the CMake package that out-of-tree plugins use:
#
#   find_package(sensorflow REQUIRED)          # with CMAKE_PREFIX_PATH=<install prefix>
#   sensorflow_add_plugin(my_blocks SOURCES my_blocks.cpp)
#
# The package provides the target sensorflow::sdk (the headers, Eigen3::Eigen, Boost::headers),
# the function sensorflow_add_plugin(), SENSORFLOW_PLUGIN_DIR (the installed plugin folder),
# SENSORFLOW_EXECUTABLE and the imported executable sensorflow::sensorflow.
# The `sensorflow` command and the in-tree plugins have their own install rules beside their
# targets; everything here is relative to the install prefix, so the installation can be moved.
include(CMakePackageConfigHelpers)

set(SENSORFLOW_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/sensorflow CACHE STRING
  "Folder (relative to the install prefix) for sensorflow's CMake package files")
mark_as_advanced(SENSORFLOW_INSTALL_CMAKEDIR)

# The SDK headers: the whole tree, so that new subfolders (estimation/, ...) are installed too.
# Only headers are picked, so that editor backups and notes in the tree stay out.
install(TARGETS sensorflow_sdk EXPORT sensorflowTargets)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/framework/include/sensorflow
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h" PATTERN "*.ipp" PATTERN "*.inl")
install(EXPORT sensorflowTargets
  NAMESPACE sensorflow::
  FILE sensorflowTargets.cmake
  DESTINATION ${SENSORFLOW_INSTALL_CMAKEDIR})

# The plugin folder exists even when every plugin family was excluded from the build, so that the
# package config can check it.
install(DIRECTORY DESTINATION ${SENSORFLOW_INSTALL_PLUGIN_DIR})

configure_package_config_file(
  ${CMAKE_CURRENT_LIST_DIR}/sensorflowConfig.cmake.in
  ${PROJECT_BINARY_DIR}/sensorflowConfig.cmake
  INSTALL_DESTINATION ${SENSORFLOW_INSTALL_CMAKEDIR}
  PATH_VARS SENSORFLOW_INSTALL_PLUGIN_DIR CMAKE_INSTALL_BINDIR)
# Plugins are loaded by an exact ABI check, and the ABI may change with any 0.x minor release.
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/sensorflowConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/sensorflowConfig.cmake
  ${PROJECT_BINARY_DIR}/sensorflowConfigVersion.cmake
  ${CMAKE_CURRENT_LIST_DIR}/SensorflowPlugin.cmake
  DESTINATION ${SENSORFLOW_INSTALL_CMAKEDIR})
