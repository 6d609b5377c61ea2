// Turns the filter library's FilterDesignError (which names the offending function argument) into
// a ConfigError at the matching parameter of the graph file.
#pragma once

#include <sensorflow/dsp/filter_design_error.hpp>
#include <sensorflow/sdk.hpp>

#include <initializer_list>
#include <string>
#include <utility>

namespace sensorflow::prefilters {

/// A library argument name and the block parameter it comes from.
struct ArgumentName {
    const char* argument;
    const char* parameter;
};

/// Runs `design()`; a FilterDesignError becomes a ConfigError located at the parameter named by
/// `names` (or the argument's own name, when the block uses the same one). "fs_hz" errors point
/// at the block, since the rate comes from the input stream.
template <class Design>
auto designed(const Parameters& params, std::initializer_list<ArgumentName> names,
              Design&& design) {
    try {
        return std::forward<Design>(design)();
    } catch (const dsp::FilterDesignError& e) {
        std::string name = e.parameter();
        for (const ArgumentName& n : names)
            if (name == n.argument) {
                name = n.parameter;
                break;
            }
        std::string message = e.what();
        std::string hint;
        if (message.find("Nyquist") != std::string::npos)
            hint = "lower " + name + ", or raise the input's sample rate";
        else if (message.find("reversed") != std::string::npos)
            hint = "swap low_hz and high_hz";
        throw ConfigError(name + ": " + message, params.where(name), hint);
    }
}

} // namespace sensorflow::prefilters
