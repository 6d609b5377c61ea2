# The runtime: plugin loading, graph files, validation, planning, execution. Linked into the
# `sensorflow` command, the tests and the benchmarks; plugins never see it.
add_library(sensorflow_runtime STATIC
  diagnostics.cpp
  elementwise_fusion.cpp
  executor.cpp
  latency.cpp
  missing_data.cpp
  graph_document.cpp
  nearest_name.cpp
  parameter_check.cpp
  plan.cpp
  plan_text.cpp
  plugin_registry.cpp
  output_commit.cpp
  session.cpp
  stale_outputs.cpp
  batch.cpp)
add_library(sensorflow::runtime ALIAS sensorflow_runtime)
target_include_directories(sensorflow_runtime PUBLIC ${PROJECT_SOURCE_DIR}/framework)
find_package(Threads REQUIRED)
target_link_libraries(sensorflow_runtime PUBLIC sensorflow::sdk tomlplusplus::tomlplusplus Threads::Threads
  Boost::filesystem ${CMAKE_DL_LIBS})
file(RELATIVE_PATH relative_plugin_dir
  ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR} ${CMAKE_INSTALL_PREFIX}/${SENSORFLOW_INSTALL_PLUGIN_DIR})
target_compile_definitions(sensorflow_runtime PRIVATE
  SENSORFLOW_RELATIVE_PLUGIN_DIR="${relative_plugin_dir}"
  SENSORFLOW_INSTALLED_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${SENSORFLOW_INSTALL_PLUGIN_DIR}")
sensorflow_strict_warnings(sensorflow_runtime)

# Batch across machines: only with MPI (OpenMPI from Debian); off when it is absent.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  set(mpi_default ON)
else()
  set(mpi_default OFF)
endif()
option(SENSORFLOW_WITH_MPI "Build `sensorflow batch` with MPI support" ${mpi_default})
if(SENSORFLOW_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_sources(sensorflow_runtime PRIVATE batch_mpi.cpp)
  target_link_libraries(sensorflow_runtime PUBLIC MPI::MPI_CXX)
  target_compile_definitions(sensorflow_runtime PUBLIC SENSORFLOW_WITH_MPI=1)
endif()
