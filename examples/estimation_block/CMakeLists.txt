# An out-of-tree sensorflow plugin whose block uses the SDK's estimation library (an extended
# Kalman filter), built against an installed sensorflow.
#
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<sensorflow install prefix>
#   cmake --build build
#   <prefix>/bin/sensorflow --plugin-path build run graph.toml
cmake_minimum_required(VERSION 3.25)
project(sensorflow_estimation_block VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The estimation library is part of the header-only SDK: sensorflow::sdk brings it, with the Eigen
# it is written in (including Eigen's AutoDiff module, used for the Jacobians). Nothing else to link.
find_package(sensorflow 0.1 REQUIRED)

# Builds libsensorflow_tilt_ekf.so in the build folder.
sensorflow_add_plugin(tilt_ekf SOURCES tilt_ekf.cpp)
target_compile_options(tilt_ekf PRIVATE -Wall -Wextra)

message(STATUS "sensorflow ${sensorflow_VERSION}: ${SENSORFLOW_EXECUTABLE}, "
               "built-in plugins in ${SENSORFLOW_PLUGIN_DIR}")
