// Complex frequency response at given frequencies (scipy.signal.sosfreqz / freqz with worN=freqs).
#pragma once

#include "sensorflow/dsp/sos.hpp"

#include <cmath>
#include <complex>
#include <span>
#include <vector>

namespace sensorflow::dsp {

/// H(exp(i 2 pi f / fs)) of the cascade at each frequency in Hz; equals
/// scipy.signal.sosfreqz(sos, worN=frequencies_hz, fs=fs_hz)[1].
std::vector<std::complex<double>>
sos_frequency_response(const Sos& sos, std::span<const double> frequencies_hz, double fs_hz);

/// Same for FIR taps: scipy.signal.freqz(taps, worN=frequencies_hz, fs=fs_hz)[1].
std::vector<std::complex<double>> fir_frequency_response(std::span<const double> taps,
                                                         std::span<const double> frequencies_hz,
                                                         double fs_hz);

/// 20 log10 |h| (-inf at an exact zero).
inline double magnitude_db(std::complex<double> h) {
    return 20.0 * std::log10(std::abs(h));
}
/// Phase in radians, in (-pi, pi].
inline double phase_rad(std::complex<double> h) {
    return std::arg(h);
}

} // namespace sensorflow::dsp
