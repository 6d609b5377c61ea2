// Second-order sections in scipy's layout, the common currency of the IIR designers and filters.
#pragma once

#include <array>
#include <optional>
#include <string_view>
#include <vector>

namespace sensorflow::dsp {

/// One biquad: [b0, b1, b2, a0, a1, a2] with a0 == 1, exactly scipy's `sos` row layout.
using SosSection = std::array<double, 6>;

/// A cascade of sections applied in order (first row first), like scipy's (n_sections, 6) array.
using Sos = std::vector<SosSection>;

enum class Band { lowpass, highpass, bandpass, bandstop };

/// "lowpass", "highpass", "bandpass", "bandstop".
std::string_view band_name(Band band);

/// Inverse of band_name(); also accepts scipy's short forms "low", "high", "band", "stop".
std::optional<Band> parse_band(std::string_view name);

/// Checks that `sos` can be run: at least one section, finite coefficients, a0 == 1.
/// Throws FilterDesignError naming the parameter "sos".
void validate_sos(const Sos& sos);

} // namespace sensorflow::dsp
