# `sensorflow batch` end to end: failure isolation, sweeps, kill -9 and --resume.
add_test(NAME batch_tests COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/batch_tests.sh $<TARGET_FILE:sensorflow>)

# The same batch across ranks, when built with MPI and mpirun is there.
find_program(SENSORFLOW_MPIRUN NAMES mpirun mpiexec)
if(SENSORFLOW_WITH_MPI AND SENSORFLOW_MPIRUN)
  add_test(NAME batch_mpi_tests
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_tests.sh $<TARGET_FILE:sensorflow> ${SENSORFLOW_MPIRUN})
endif()
