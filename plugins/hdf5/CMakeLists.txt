# HDF5 files: hdf5_source and hdf5_sink (Debian's libhdf5-dev, the serial build, found by
# pkg-config; -DSENSORFLOW_EXCLUDE_FOLDERS=hdf5 leaves the family out).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
sensorflow_add_plugin(hdf5 SOURCES hdf5_plugin.cpp hdf5_handles.cpp hdf5_source.cpp
  hdf5_sink.cpp LIBRARIES PkgConfig::HDF5)
