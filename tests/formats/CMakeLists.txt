# HDF5 and MATLAB files through the `sensorflow` command, against files written by h5py,
# scipy.io and hdf5storage (tests/reference/formats, scripts/reference/formats_hdf5_mat.py); the
# sink's files are read back with h5py (Debian's python3-h5py).
if(NOT TARGET hdf5 OR NOT TARGET matlab)
  return()
endif()
add_test(NAME formats_hdf5_mat
  COMMAND ${SENSORFLOW_TEST_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(formats_hdf5_mat PROPERTIES
  ENVIRONMENT "SENSORFLOW_CLI=$<TARGET_FILE:sensorflow>;SENSORFLOW_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  LABELS formats
  TIMEOUT 300)
