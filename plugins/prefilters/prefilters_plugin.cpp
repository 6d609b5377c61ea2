// The prefilter blocks (section 2.1 of the paper: filtering in the frequency domain before the
// model-based corrections), designed with the sensorflow_filter_design library.
#include "fir_blocks.hpp"
#include "sos_blocks.hpp"

using namespace sensorflow::prefilters;

SENSORFLOW_PLUGIN("prefilters", sensorflow::block<Butterworth>(), sensorflow::block<Chebyshev1>(),
                  sensorflow::block<Notch>(), sensorflow::block<ExponentialSmoothing>(),
                  sensorflow::block<FirLowpass>(), sensorflow::block<MovingAverage>(),
                  sensorflow::block<Decimate>())
