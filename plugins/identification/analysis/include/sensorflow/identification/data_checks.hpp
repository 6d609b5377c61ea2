// The guard rails every analysis runs first. Identification tools that return a NaN curve or a
// NaN fit for a short or gappy record leave the user guessing; these say what is wrong and where.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>

namespace sensorflow::identification {

/// Throws DataError naming the index of the first NaN or infinite sample. Gaps must be handled
/// (cut, interpolated) before identification: every estimator here assumes uniform sampling.
void require_finite(std::span<const double> samples, std::string_view what);

/// Throws DataError when fewer than `minimum` samples are given; `why` says what needs them.
void require_length(std::span<const double> samples, std::size_t minimum, std::string_view what,
                    std::string_view why);

/// Throws DataError when every sample has the same value (a stuck sensor, a zero-filled file).
void require_not_constant(std::span<const double> samples, std::string_view what);

/// Throws ConfigError unless `sample_rate_hz` is finite and positive.
void require_sample_rate(double sample_rate_hz);

/// Throws ProcessingError when an estimate came out NaN or infinite.
void require_finite_result(double value, std::string_view what);

} // namespace sensorflow::identification
