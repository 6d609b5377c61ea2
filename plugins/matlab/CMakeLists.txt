# MATLAB files: mat_source (Debian's libmatio-dev, which reads v4, v5/v7 and, through HDF5, v7.3;
# found by pkg-config; -DSENSORFLOW_EXCLUDE_FOLDERS=matlab leaves the family out).
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
sensorflow_add_plugin(matlab SOURCES matlab_plugin.cpp mat_source.cpp LIBRARIES PkgConfig::MATIO)
