#include "psd_sink.hpp"

using namespace sensorflow::spectral;

SENSORFLOW_PLUGIN("spectral", sensorflow::block<PsdSink>())
