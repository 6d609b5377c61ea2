#include "binary_source.hpp"
#include "csv_source.hpp"
#include "deterministic_signals.hpp"

using namespace sensorflow::sources;

SENSORFLOW_PLUGIN("sources", sensorflow::block<CsvSource>(), sensorflow::block<BinarySource>(),
                  sensorflow::block<Constant>(), sensorflow::block<Step>(),
                  sensorflow::block<Ramp>(), sensorflow::block<Sine>(),
                  sensorflow::block<WhiteNoise>())
