#include "sensorflow/identification/data_checks.hpp"

#include "sensorflow/errors.hpp"

#include <cmath>
#include <string>

namespace sensorflow::identification {

void require_finite(std::span<const double> samples, std::string_view what) {
    for (std::size_t i = 0; i < samples.size(); ++i) {
        if (!std::isfinite(samples[i])) {
            throw DataError(std::string(what) + ": sample " + std::to_string(i) + " is " +
                            (std::isnan(samples[i]) ? "NaN" : "infinite") +
                            "; remove or fill gaps before identification");
        }
    }
}

void require_length(std::span<const double> samples, std::size_t minimum, std::string_view what,
                    std::string_view why) {
    if (samples.size() < minimum) {
        throw DataError(std::string(what) + ": " + std::to_string(samples.size()) +
                        " samples, but " + std::string(why) + " needs at least " +
                        std::to_string(minimum));
    }
}

void require_not_constant(std::span<const double> samples, std::string_view what) {
    for (double sample : samples) {
        if (sample != samples.front()) return;
    }
    throw DataError(std::string(what) + ": all " + std::to_string(samples.size()) +
                    " samples are equal; a constant record carries no noise to identify");
}

void require_sample_rate(double sample_rate_hz) {
    if (!std::isfinite(sample_rate_hz) || sample_rate_hz <= 0.0) {
        throw ConfigError("sample rate must be finite and positive, got " +
                          std::to_string(sample_rate_hz) + " Hz");
    }
}

void require_finite_result(double value, std::string_view what) {
    if (!std::isfinite(value)) {
        throw ProcessingError(std::string(what) + " is not finite; the fit failed");
    }
}

} // namespace sensorflow::identification
