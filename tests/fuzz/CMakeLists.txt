# The fuzz targets' committed corpora replayed as ordinary tests (g++, and the sanitizer build):
# every input the fuzzers kept, and every crash they found, stays a regression test. The fuzzing
# itself needs clang and libFuzzer: scripts/fuzz.sh.
add_executable(graph_loader_replay graph_loader_fuzz.cpp replay_main.cpp)
target_link_libraries(graph_loader_replay PRIVATE sensorflow::runtime)
target_compile_definitions(graph_loader_replay PRIVATE
  SENSORFLOW_FUZZ_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}")
sensorflow_strict_warnings(graph_loader_replay)
add_dependencies(graph_loader_replay timing sources sinks arithmetic prefilters corrections
                 estimators identification gyro simulators)
add_test(NAME graph_loader_corpus COMMAND graph_loader_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/graph)
set_tests_properties(graph_loader_corpus PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

add_executable(csv_reader_replay csv_reader_fuzz.cpp replay_main.cpp
               ${PROJECT_SOURCE_DIR}/plugins/sources/csv_reader.cpp)
target_include_directories(csv_reader_replay PRIVATE ${PROJECT_SOURCE_DIR}/plugins/sources)
target_link_libraries(csv_reader_replay PRIVATE sensorflow::sdk)
sensorflow_strict_warnings(csv_reader_replay)
add_test(NAME csv_reader_corpus COMMAND csv_reader_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/csv)
