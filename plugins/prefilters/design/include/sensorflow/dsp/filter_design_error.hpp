// The one exception type of the filter library: a parameter that cannot give a working filter.
#pragma once

#include <stdexcept>
#include <string>

namespace sensorflow::dsp {

/// Thrown for any parameter that cannot give a working filter. `parameter()` is the name of the
/// offending function argument (for example "order", "f1_hz", "fs_hz") so that a block wrapper can
/// point at the matching value of its graph file; what() is a full sentence for the user.
class FilterDesignError : public std::invalid_argument {
public:
    FilterDesignError(std::string parameter, const std::string& message);
    const std::string& parameter() const noexcept { return parameter_; }

private:
    std::string parameter_;
};

} // namespace sensorflow::dsp
