#include "hdf5_sink.hpp"
#include "hdf5_source.hpp"

SENSORFLOW_PLUGIN("hdf5", sensorflow::block<sensorflow::hdf5::Hdf5Source>(),
                  sensorflow::block<sensorflow::hdf5::Hdf5Sink>())
