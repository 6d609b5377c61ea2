// Blocks that regroup and transform the channels of multichannel streams.
#include "axis_map.hpp"
#include "merge.hpp"
#include "norm.hpp"
#include "pick.hpp"

using namespace sensorflow::channels;

SENSORFLOW_PLUGIN("channels", sensorflow::block<Pick>(), sensorflow::block<Merge>(),
                  sensorflow::block<Norm>(), sensorflow::block<AxisMap>())
