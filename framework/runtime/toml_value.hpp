// toml++ nodes to SDK values (the SDK's sensorflow/toml_value.hpp), under the runtime's names.
#pragma once

#include <sensorflow/toml_value.hpp>

namespace sensorflow::runtime {

using sensorflow::location_of;
using sensorflow::to_value;

} // namespace sensorflow::runtime
