// Welch's averaged periodogram, streamed: samples arrive in any chunks, each complete segment of
// `segment` samples (consecutive segments `segment - overlap` apart, the last partial one
// dropped) is detrended, windowed, transformed and its periodogram added to the sum. Memory: one
// segment. The same estimate as scipy.signal.welch(x, fs, window, nperseg, noverlap, detrend,
// return_onesided=True, scaling="density", average="mean"):
//   P(f_k) = c_k / (fs sum w^2) * mean over segments |sum_t w_t d_t e^{-2 pi i k t / L}|^2,
// d the detrended segment, f_k = k fs / L, k = 0 .. L/2, c_k = 2 except at 0 and (L even) at
// fs/2, where c_k = 1: the one-sided density in unit^2/Hz, whose integral over 0 .. fs/2 is the
// variance. Windows are scipy's periodic ("DFT-even") forms, as welch uses them.
// FFTW (Debian libfftw3-dev) does the transforms: any segment length, a plan made once.
#pragma once

#include <fftw3.h>

#include <cmath>
#include <cstddef>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace sensorflow::spectral {

enum class Window { hann, hamming, blackman, boxcar };
enum class Detrend { none, constant, linear };

inline std::vector<double> window_coefficients(Window w, std::size_t length) {
    std::vector<double> c(length, 1.0);
    const double n = static_cast<double>(length); // periodic: the period is the length
    for (std::size_t t = 0; t < length; ++t) {
        const double x = 2.0 * std::numbers::pi * static_cast<double>(t) / n;
        switch (w) {
        case Window::hann:
            c[t] = 0.5 - 0.5 * std::cos(x);
            break;
        case Window::hamming:
            c[t] = 0.54 - 0.46 * std::cos(x);
            break;
        case Window::blackman:
            c[t] = 0.42 - 0.5 * std::cos(x) + 0.08 * std::cos(2.0 * x);
            break;
        case Window::boxcar:
            break;
        }
    }
    return c;
}

class WelchEstimator {
public:
    WelchEstimator(std::size_t segment, std::size_t overlap, Window window, Detrend detrend)
        : segment_(segment)
        , step_(segment - overlap)
        , detrend_(detrend)
        , window_(window_coefficients(window, segment))
        , sum_(segment / 2 + 1, 0.0) {
        if (segment < 2 || overlap >= segment)
            throw std::invalid_argument("Welch: segment >= 2 and overlap < segment");
        in_ = static_cast<double*>(fftw_malloc(sizeof(double) * segment));
        out_ = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * (segment / 2 + 1)));
        if (!in_ || !out_) throw std::bad_alloc();
        plan_ = fftw_plan_dft_r2c_1d(static_cast<int>(segment), in_, out_, FFTW_ESTIMATE);
        for (double c : window_) window_power_ += c * c;
    }
    ~WelchEstimator() {
        if (plan_) fftw_destroy_plan(plan_);
        fftw_free(in_);
        fftw_free(out_);
    }
    WelchEstimator(const WelchEstimator&) = delete;
    WelchEstimator& operator=(const WelchEstimator&) = delete;

    /// Samples in order; a segment holding a missing (NaN) sample is left out (counted).
    void push(double v) {
        pending_.push_back(v);
        if (pending_.size() < segment_) return;
        add_segment();
        pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(step_));
    }

    std::size_t segments() const { return segments_; }
    std::size_t skipped_segments() const { return skipped_; }
    std::size_t bins() const { return sum_.size(); }

    /// The one-sided density at bin k (f = k fs / segment), unit^2/Hz.
    std::vector<double> density(double sample_rate_hz) const {
        std::vector<double> p(sum_.size());
        const double scale =
            1.0 / (sample_rate_hz * window_power_ * static_cast<double>(segments_));
        for (std::size_t k = 0; k < p.size(); ++k) {
            const bool single = k == 0 || (segment_ % 2 == 0 && k == p.size() - 1);
            p[k] = sum_[k] * scale * (single ? 1.0 : 2.0);
        }
        return p;
    }

private:
    void add_segment() {
        const std::size_t n = segment_;
        for (std::size_t t = 0; t < n; ++t) {
            if (std::isnan(pending_[t])) {
                ++skipped_;
                return;
            }
        }
        double a = 0.0, b = 0.0; // d_t = x_t - (a + b (t - centre))
        const double centre = 0.5 * static_cast<double>(n - 1);
        if (detrend_ != Detrend::none) {
            for (std::size_t t = 0; t < n; ++t) a += pending_[t];
            a /= static_cast<double>(n);
        }
        if (detrend_ == Detrend::linear) {
            double sxy = 0.0, sxx = 0.0;
            for (std::size_t t = 0; t < n; ++t) {
                const double u = static_cast<double>(t) - centre;
                sxy += u * (pending_[t] - a);
                sxx += u * u;
            }
            b = sxy / sxx;
        }
        for (std::size_t t = 0; t < n; ++t)
            in_[t] = window_[t] * (pending_[t] - a - b * (static_cast<double>(t) - centre));
        fftw_execute(plan_);
        for (std::size_t k = 0; k < sum_.size(); ++k)
            sum_[k] += out_[k][0] * out_[k][0] + out_[k][1] * out_[k][1];
        ++segments_;
    }

    std::size_t segment_, step_;
    Detrend detrend_;
    std::vector<double> window_, sum_, pending_;
    double window_power_ = 0.0;
    double* in_ = nullptr;
    fftw_complex* out_ = nullptr;
    fftw_plan plan_ = nullptr;
    std::size_t segments_ = 0, skipped_ = 0;
};

} // namespace sensorflow::spectral
