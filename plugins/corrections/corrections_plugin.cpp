// Corrections (paper section 2.1) and the temperature calibration fit (section 2.2).
#include "pointwise_blocks.hpp"
#include "polyfit_sink.hpp"

using namespace sensorflow::corrections;

SENSORFLOW_PLUGIN("corrections", sensorflow::block<TemperatureCorrection>(),
                  sensorflow::block<Polynomial>(), sensorflow::block<ScaleOffset>(),
                  sensorflow::block<Clip>(), sensorflow::block<UnitConvert>(),
                  sensorflow::block<PolyfitSink>(), sensorflow::block<ThermalRamp>())
