cmake_minimum_required(VERSION 3.25)
project(sensorflow VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Dataflow graphs of plugin blocks for correcting microsensor signals")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SENSORFLOW_BUILD_TESTS "Build the test suite" ON)
option(SENSORFLOW_BUILD_BENCH "Build the benchmarks" ON)
set(SENSORFLOW_EXCLUDE_FOLDERS "" CACHE STRING
  "Plugin, test or benchmark folders to leave out of the build (a list of folder names)")
option(SENSORFLOW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(SENSORFLOW_MAX_FIXED_STATES 8 CACHE STRING
  "Largest filter state size compiled as a fixed-size Eigen instantiation (2..16; see fixed_sizes.hpp)")

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SensorflowWarnings)
include(SensorflowFolders)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS filesystem)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
# Every JSON output goes through one library (valid JSON whatever a string holds).
find_package(nlohmann_json 3.10 REQUIRED)

if(SENSORFLOW_SANITIZE)
  # -O1 is AddressSanitizer's recommended level: at -O0 the Eigen-heavy tests run about ten times
  # slower. -g1 (line tables) is all a sanitizer report needs and halves the debug information.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
                      -O1 -g1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(NOT SENSORFLOW_MAX_FIXED_STATES EQUAL 8)
  add_compile_definitions(SENSORFLOW_ESTIMATION_MAX_FIXED_STATES=${SENSORFLOW_MAX_FIXED_STATES})
endif()

# The build tree mirrors the install layout (bin/ and the plugin folder) so that the command finds
# its plugins by one relative path whether it runs from the build tree or from an installation.
set(SENSORFLOW_INSTALL_PLUGIN_DIR ${CMAKE_INSTALL_LIBDIR}/sensorflow/plugins)
set(SENSORFLOW_BUILD_PLUGIN_DIR ${CMAKE_BINARY_DIR}/${SENSORFLOW_INSTALL_PLUGIN_DIR})

add_subdirectory(framework)
add_subdirectory(plugins)
# Install rules and the package config that out-of-tree plugins use (find_package(sensorflow)).
include(SensorflowInstall OPTIONAL)

if(SENSORFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SENSORFLOW_BUILD_BENCH)
  add_subdirectory(bench)
endif()
