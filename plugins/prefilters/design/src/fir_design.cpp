#include "sensorflow/dsp/fir_design.hpp"

#include "sensorflow/dsp/filter_design_error.hpp"

#include <cmath>
#include <numbers>
#include <string>

namespace sensorflow::dsp {
namespace {

/// Modified Bessel function I0 by its power series sum ((x/2)^k / k!)^2: all terms are positive,
/// so it is accurate to a few ulps for the window shapes in use (|x| up to a few tens).
double bessel_i0(double x) {
    const double quarter_x_squared = 0.25 * x * x;
    double term = 1.0;
    double sum = 1.0;
    for (int k = 1; k < 500; ++k) {
        term *= quarter_x_squared / (static_cast<double>(k) * k);
        sum += term;
        if (term < sum * 1e-17) break;
    }
    return sum;
}

/// scipy general_cosine(M, a, sym=True): sum_k a[k] cos(k fac), fac = linspace(-pi, pi, M).
std::vector<double> cosine_sum_window(std::size_t length, std::initializer_list<double> weights) {
    std::vector<double> w(length, 0.0);
    const double step = 2.0 * std::numbers::pi / static_cast<double>(length - 1);
    for (std::size_t i = 0; i < length; ++i) {
        const double fac =
            i + 1 == length ? std::numbers::pi : static_cast<double>(i) * step - std::numbers::pi;
        double k = 0.0;
        for (double a : weights) {
            w[i] += a * std::cos(k * fac);
            k += 1.0;
        }
    }
    return w;
}

double sinc(double x) {
    if (x == 0.0) return 1.0;
    const double y = std::numbers::pi * x;
    return std::sin(y) / y;
}

} // namespace

std::optional<WindowKind> parse_window_kind(std::string_view name) {
    if (name == "hamming") return WindowKind::hamming;
    if (name == "blackman") return WindowKind::blackman;
    if (name == "kaiser") return WindowKind::kaiser;
    return std::nullopt;
}

std::vector<double> window_coefficients(const Window& window, std::size_t length) {
    if (window.kind == WindowKind::kaiser &&
        (!std::isfinite(window.kaiser_beta) || window.kaiser_beta < 0.0))
        throw FilterDesignError("kaiser_beta",
                                "Kaiser window shape kaiser_beta must be >= 0, got " +
                                    std::to_string(window.kaiser_beta));
    if (length <= 1) return std::vector<double>(length, 1.0);
    switch (window.kind) {
    case WindowKind::hamming:
        return cosine_sum_window(length, {0.54, 1.0 - 0.54});
    case WindowKind::blackman:
        return cosine_sum_window(length, {0.42, 0.50, 0.08});
    case WindowKind::kaiser:
        break;
    }
    std::vector<double> w(length);
    const double alpha = static_cast<double>(length - 1) / 2.0;
    const double norm = bessel_i0(window.kaiser_beta);
    for (std::size_t n = 0; n < length; ++n) {
        const double r = (static_cast<double>(n) - alpha) / alpha;
        w[n] = bessel_i0(window.kaiser_beta * std::sqrt(1.0 - r * r)) / norm;
    }
    return w;
}

std::vector<double> design_fir_lowpass(std::size_t numtaps, double cutoff_hz, double fs_hz,
                                       const Window& window) {
    if (numtaps < 1) throw FilterDesignError("numtaps", "an FIR filter needs at least one tap");
    if (!std::isfinite(fs_hz) || fs_hz <= 0.0)
        throw FilterDesignError("fs_hz", "sample rate fs_hz must be positive and finite");
    const double nyquist = 0.5 * fs_hz;
    if (!std::isfinite(cutoff_hz) || cutoff_hz <= 0.0 || cutoff_hz >= nyquist)
        throw FilterDesignError("cutoff_hz",
                                "cutoff cutoff_hz = " + std::to_string(cutoff_hz) +
                                    " Hz must lie strictly between 0 and the Nyquist frequency " +
                                    std::to_string(nyquist) + " Hz");
    const double right = cutoff_hz / nyquist;
    const double alpha = 0.5 * static_cast<double>(numtaps - 1);
    const std::vector<double> w = window_coefficients(window, numtaps);
    std::vector<double> h(numtaps);
    double sum = 0.0;
    for (std::size_t i = 0; i < numtaps; ++i) {
        const double m = static_cast<double>(i) - alpha;
        h[i] = right * sinc(right * m) * w[i];
        sum += h[i];
    }
    for (double& tap : h) tap /= sum; // unit gain at DC, firwin's scale=True
    return h;
}

std::vector<double> design_moving_average(std::size_t length) {
    if (length < 1) throw FilterDesignError("length", "a moving average needs at least one sample");
    return std::vector<double>(length, 1.0 / static_cast<double>(length));
}

} // namespace sensorflow::dsp
