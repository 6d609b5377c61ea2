// The size check of the per-sample output spans that the filters' run() write into, shared by the
// linear filter and the pseudo-model EKF.
#pragma once

#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>

namespace sensorflow::estimation::detail {

/// Throws std::invalid_argument unless `s` is empty (not written) or holds `per` values for each
/// of `count` samples. `filter` and `name` name the output in the message ("filter", "state").
inline void require_output_size(std::span<double> s, std::size_t count, std::size_t per,
                                const char* filter, const char* name) {
    if (!s.empty() && s.size() < count * per)
        throw std::invalid_argument(std::string(filter) + " output '" + name + "' holds " +
                                    std::to_string(s.size()) + " values, " +
                                    std::to_string(count * per) + " needed");
}

} // namespace sensorflow::estimation::detail
