// Zeros, poles and gain of a transfer function, and the analog design steps that act on them.
// Internal to the design library. Each step follows scipy.signal's operation order (including
// numpy's complex division) so that the designed sections agree with scipy to rounding.
#pragma once

#include "sensorflow/dsp/sos.hpp"

#include <complex>
#include <vector>

namespace sensorflow::dsp::detail {

using Complex = std::complex<double>;

struct Zpk {
    std::vector<Complex> zeros;
    std::vector<Complex> poles;
    double gain = 1.0;
};

/// numpy's complex division (Smith's method with a reciprocal), which differs from std::complex's
/// in the last bit; used wherever scipy divides complex arrays.
Complex numpy_divide(Complex numerator, Complex denominator);

Zpk butterworth_prototype(int order);                    // scipy buttap
Zpk chebyshev1_prototype(int order, double ripple_db);   // scipy cheb1ap
Zpk lowpass_to_lowpass(const Zpk& prototype, double wo); // scipy lp2lp_zpk
Zpk lowpass_to_highpass(const Zpk& prototype, double wo);
Zpk lowpass_to_bandpass(const Zpk& prototype, double wo, double bw);
Zpk lowpass_to_bandstop(const Zpk& prototype, double wo, double bw);
Zpk bilinear(const Zpk& analog, double fs); // scipy bilinear_zpk, no pre-warping

/// scipy zpk2sos(z, p, k, pairing='nearest') for a digital filter.
Sos zpk_to_sos(const Zpk& digital);

} // namespace sensorflow::dsp::detail
