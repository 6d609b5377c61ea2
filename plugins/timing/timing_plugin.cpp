#include "align.hpp"
#include "integrate.hpp"
#include "mask.hpp"
#include "offset_estimate.hpp"
#include "resample.hpp"
#include "sampling_report.hpp"

using namespace sensorflow::timing;

SENSORFLOW_PLUGIN("timing", sensorflow::block<SamplingReport>(), sensorflow::block<Resample>(),
                  sensorflow::block<Align>(), sensorflow::block<Integrate>(),
                  sensorflow::block<OffsetEstimate>(), sensorflow::block<Mask>())
