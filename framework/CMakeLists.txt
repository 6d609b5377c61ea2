# The SDK: header-only, what plugins (in this tree and out of it) compile against.
add_library(sensorflow_sdk INTERFACE)
add_library(sensorflow::sdk ALIAS sensorflow_sdk)
set_target_properties(sensorflow_sdk PROPERTIES EXPORT_NAME sdk)
target_include_directories(sensorflow_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sensorflow_sdk INTERFACE Eigen3::Eigen Boost::headers
                      nlohmann_json::nlohmann_json)
target_compile_features(sensorflow_sdk INTERFACE cxx_std_20)
# No fused multiply-add contraction, in every block built against the SDK: a fused chain of
# blocks (elementwise_step.hpp) must compute what each block computes alone, bit for bit, and
# results must not depend on whether the compiler targets a CPU with FMA.
target_compile_options(sensorflow_sdk INTERFACE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)

add_subdirectory(estimation)
add_subdirectory(runtime)
add_subdirectory(cli)
add_subdirectory(python)
