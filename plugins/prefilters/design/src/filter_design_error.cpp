#include "sensorflow/dsp/filter_design_error.hpp"

#include <utility>

namespace sensorflow::dsp {

FilterDesignError::FilterDesignError(std::string parameter, const std::string& message)
    : std::invalid_argument(message)
    , parameter_(std::move(parameter)) {}

} // namespace sensorflow::dsp
