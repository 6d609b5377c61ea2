# An out-of-tree sensorflow plugin: one block, built against an installed sensorflow.
#
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<sensorflow install prefix>
#   cmake --build build
#   <prefix>/bin/sensorflow --plugin-path build run graph.toml
cmake_minimum_required(VERSION 3.25)
project(sensorflow_custom_block VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Brings the SDK (sensorflow::sdk, C++20, Eigen, Boost) and sensorflow_add_plugin().
find_package(sensorflow 0.1 REQUIRED)

# Builds libsensorflow_rate_of_change.so in the build folder: the `libsensorflow_` prefix is what
# sensorflow looks for in a plugin folder. `cmake --install` puts it in
# <prefix>/${SENSORFLOW_INSTALL_PLUGIN_DIR}; into sensorflow's own prefix, it is found by default.
sensorflow_add_plugin(rate_of_change SOURCES rate_of_change.cpp)
target_compile_options(rate_of_change PRIVATE -Wall -Wextra)

message(STATUS "sensorflow ${sensorflow_VERSION}: ${SENSORFLOW_EXECUTABLE}, "
               "built-in plugins in ${SENSORFLOW_PLUGIN_DIR}")
