#include "sensorflow/dsp/iir_design.hpp"

#include "sensorflow/dsp/filter_design_error.hpp"
#include "zpk.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

namespace sensorflow::dsp {
namespace {

enum class Family { butterworth, chebyshev1 };

std::string number(double v) {
    std::ostringstream s;
    s.precision(12);
    s << v;
    return s.str();
}

void check_sample_rate(double fs_hz) {
    if (!std::isfinite(fs_hz) || fs_hz <= 0.0)
        throw FilterDesignError("fs_hz", "sample rate fs_hz must be positive and finite, got " +
                                             number(fs_hz) + " Hz");
}

void check_inside_nyquist(const char* parameter, const char* role, double f_hz, double fs_hz) {
    if (!std::isfinite(f_hz) || f_hz <= 0.0 || f_hz >= fs_hz / 2.0)
        throw FilterDesignError(
            parameter, std::string(role) + " " + parameter + " = " + number(f_hz) +
                           " Hz must lie strictly between 0 " +
                           "and the Nyquist frequency fs/2 = " + number(fs_hz / 2.0) + " Hz");
}

void check_order(int order) {
    if (order < min_iir_order || order > max_iir_order)
        throw FilterDesignError(
            "order", "filter order must be between " + std::to_string(min_iir_order) + " and " +
                         std::to_string(max_iir_order) + ", got " + std::to_string(order));
}

/// scipy iirfilter(N, Wn, rp, btype, ftype, output='sos', fs) for Butterworth and Chebyshev I.
Sos design(Family family, Band band, int order, double ripple_db, double f1_hz, double f2_hz,
           double fs_hz) {
    check_order(order);
    check_sample_rate(fs_hz);
    const bool two_edges = band == Band::bandpass || band == Band::bandstop;
    check_inside_nyquist("f1_hz", two_edges ? "lower band edge" : "cutoff", f1_hz, fs_hz);
    if (two_edges) {
        check_inside_nyquist("f2_hz", "upper band edge", f2_hz, fs_hz);
        if (!(f1_hz < f2_hz))
            throw FilterDesignError(
                "f2_hz", "band edges reversed: the upper edge f2_hz = " + number(f2_hz) +
                             " Hz must be above the lower edge f1_hz = " + number(f1_hz) + " Hz");
    }

    using namespace detail;
    const Zpk prototype = family == Family::butterworth ? butterworth_prototype(order)
                                                        : chebyshev1_prototype(order, ripple_db);

    // Pre-warp so that the bilinear transform puts the edges exactly at f1 and f2. scipy works
    // on the normalised Wn = 2 f / fs with a nominal rate of 2.
    const double nominal_fs = 2.0;
    const auto warp = [&](double f_hz) {
        const double wn = 2.0 * f_hz / fs_hz;
        return 2.0 * nominal_fs * std::tan(std::numbers::pi * wn / nominal_fs);
    };
    Zpk analog;
    const double w1 = warp(f1_hz);
    switch (band) {
    case Band::lowpass:
        analog = lowpass_to_lowpass(prototype, w1);
        break;
    case Band::highpass:
        analog = lowpass_to_highpass(prototype, w1);
        break;
    case Band::bandpass:
    case Band::bandstop: {
        const double w2 = warp(f2_hz);
        const double bw = w2 - w1;
        const double wo = std::sqrt(w1 * w2);
        analog = band == Band::bandpass ? lowpass_to_bandpass(prototype, wo, bw)
                                        : lowpass_to_bandstop(prototype, wo, bw);
        break;
    }
    }
    return zpk_to_sos(bilinear(analog, nominal_fs));
}

} // namespace

Sos design_butterworth(Band band, int order, double f1_hz, double f2_hz, double fs_hz) {
    return design(Family::butterworth, band, order, 0.0, f1_hz, f2_hz, fs_hz);
}

Sos design_chebyshev1(Band band, int order, double ripple_db, double f1_hz, double f2_hz,
                      double fs_hz) {
    if (!std::isfinite(ripple_db) || ripple_db <= 0.0)
        throw FilterDesignError("ripple_db",
                                "pass-band ripple ripple_db must be positive (dB), got " +
                                    number(ripple_db));
    return design(Family::chebyshev1, band, order, ripple_db, f1_hz, f2_hz, fs_hz);
}

SosSection design_notch(double f0_hz, double quality, double fs_hz) {
    check_sample_rate(fs_hz);
    check_inside_nyquist("f0_hz", "notch frequency", f0_hz, fs_hz);
    if (!std::isfinite(quality) || quality <= 0.0)
        throw FilterDesignError("quality",
                                "quality factor must be positive, got " + number(quality));
    // scipy _design_notch_peak_filter, Sophocles Orfanidis' formulas 11.3.4 to 11.3.7.
    const double w0 = 2.0 * f0_hz / fs_hz;
    const double bw = w0 / quality * std::numbers::pi;
    const double w0_rad = w0 * std::numbers::pi;
    const double gb = 1.0 / std::sqrt(2.0); // -3 dB
    const double beta = (std::sqrt(1.0 - std::pow(gb, 2.0)) / gb) * std::tan(bw / 2.0);
    const double gain = 1.0 / (1.0 + beta);
    const double cos_w0 = std::cos(w0_rad);
    return {gain * 1.0, gain * (-2.0 * cos_w0), gain * 1.0,
            1.0,        -2.0 * gain * cos_w0,   2.0 * gain - 1.0};
}

} // namespace sensorflow::dsp
