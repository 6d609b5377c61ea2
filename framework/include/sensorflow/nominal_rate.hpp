// The nominal rate of timestamped samples: one over the median step between the first ones, as
// a source that reads a time column declares it (the samples keep their own times).
#pragma once

#include <algorithm>
#include <optional>
#include <span>
#include <vector>

namespace sensorflow {

/// Samples whose first times are `times` (at most the first thousand matter): 1 / median
/// positive step, or nothing when fewer than two increase.
inline std::optional<double> nominal_rate(std::span<const double> times) {
    std::vector<double> steps;
    for (std::size_t i = 1; i < times.size(); ++i)
        if (times[i] > times[i - 1]) steps.push_back(times[i] - times[i - 1]);
    if (steps.empty()) return std::nullopt;
    const auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
    std::nth_element(steps.begin(), mid, steps.end());
    return 1.0 / *mid;
}

} // namespace sensorflow
