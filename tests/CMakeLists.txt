find_package(doctest REQUIRED)

add_library(sensorflow_test_main STATIC test_main.cpp)
target_link_libraries(sensorflow_test_main PUBLIC doctest::doctest)
target_compile_definitions(sensorflow_test_main PUBLIC
  SENSORFLOW_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference"
  SENSORFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SENSORFLOW_BINARY_DIR="${PROJECT_BINARY_DIR}")

# sensorflow_add_test(<name> SOURCES <files...> [LIBRARIES <targets...>])
function(sensorflow_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE sensorflow_test_main ${ARG_LIBRARIES})
  sensorflow_strict_warnings(${name})
  # Test files share heavy headers (Eigen, the estimation library, doctest): compiled four at a
  # time, each inline function they use is compiled once per four files instead of once per file
  # (the estimation tests: 68 s instead of 114 s of compile time), and the build keeps both cores
  # busy.
  set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

# Tests written in Python (pytest) run with Debian's interpreter, where python3-pytest and the
# other python3-* packages the tests use are installed.
find_program(SENSORFLOW_TEST_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SENSORFLOW_TEST_PYTHON)
  find_program(SENSORFLOW_TEST_PYTHON NAMES python3 REQUIRED)
endif()

# Each subfolder holds the tests of one part of the project.
sensorflow_add_subfolders()
