#include "sensorflow/dsp/sos.hpp"

#include "sensorflow/dsp/filter_design_error.hpp"

#include <cmath>
#include <string>

namespace sensorflow::dsp {

std::string_view band_name(Band band) {
    switch (band) {
    case Band::lowpass:
        return "lowpass";
    case Band::highpass:
        return "highpass";
    case Band::bandpass:
        return "bandpass";
    case Band::bandstop:
        return "bandstop";
    }
    return "unknown";
}

std::optional<Band> parse_band(std::string_view name) {
    if (name == "lowpass" || name == "low") return Band::lowpass;
    if (name == "highpass" || name == "high") return Band::highpass;
    if (name == "bandpass" || name == "band") return Band::bandpass;
    if (name == "bandstop" || name == "stop") return Band::bandstop;
    return std::nullopt;
}

void validate_sos(const Sos& sos) {
    if (sos.empty()) throw FilterDesignError("sos", "a filter needs at least one section");
    for (std::size_t i = 0; i < sos.size(); ++i) {
        for (double c : sos[i]) {
            if (!std::isfinite(c))
                throw FilterDesignError("sos", "section " + std::to_string(i) +
                                                   " has a non-finite coefficient");
        }
        if (sos[i][3] != 1.0)
            throw FilterDesignError("sos", "section " + std::to_string(i) +
                                               " is not normalised: a0 must be 1, got " +
                                               std::to_string(sos[i][3]));
    }
}

} // namespace sensorflow::dsp
