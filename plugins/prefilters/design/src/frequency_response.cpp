#include "sensorflow/dsp/frequency_response.hpp"

#include "sensorflow/dsp/filter_design_error.hpp"

#include <numbers>

namespace sensorflow::dsp {
namespace {

void check_rate(double fs_hz) {
    if (!std::isfinite(fs_hz) || fs_hz <= 0.0)
        throw FilterDesignError("fs_hz", "sample rate fs_hz must be positive and finite");
}

/// c[0] + c[1] z + ... by Horner's rule from the highest power, as numpy's polyval.
std::complex<double> polynomial(std::span<const double> c, std::complex<double> z) {
    std::complex<double> acc(c.back(), 0.0);
    for (std::size_t i = c.size() - 1; i-- > 0;) acc = acc * z + c[i];
    return acc;
}

std::complex<double> unit_delay(double f_hz, double fs_hz) {
    const double w = 2.0 * std::numbers::pi * f_hz / fs_hz;
    return std::exp(std::complex<double>(0.0, -w));
}

} // namespace

std::vector<std::complex<double>>
sos_frequency_response(const Sos& sos, std::span<const double> frequencies_hz, double fs_hz) {
    validate_sos(sos);
    check_rate(fs_hz);
    std::vector<std::complex<double>> h(frequencies_hz.size(), std::complex<double>(1.0, 0.0));
    for (std::size_t i = 0; i < frequencies_hz.size(); ++i) {
        const std::complex<double> z = unit_delay(frequencies_hz[i], fs_hz);
        for (const SosSection& s : sos) {
            h[i] *= polynomial(std::span(s).first(3), z) / polynomial(std::span(s).last(3), z);
        }
    }
    return h;
}

std::vector<std::complex<double>> fir_frequency_response(std::span<const double> taps,
                                                         std::span<const double> frequencies_hz,
                                                         double fs_hz) {
    if (taps.empty()) throw FilterDesignError("taps", "an FIR filter needs at least one tap");
    check_rate(fs_hz);
    std::vector<std::complex<double>> h(frequencies_hz.size());
    for (std::size_t i = 0; i < frequencies_hz.size(); ++i)
        h[i] = polynomial(taps, unit_delay(frequencies_hz[i], fs_hz));
    return h;
}

} // namespace sensorflow::dsp
