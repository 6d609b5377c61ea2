// Accumulators behind the metrics sink's windowed figures. An error signal is split, window by
// window, into its window mean (the slow part: bias and drift) and the deviations from that mean
// (the fast part: noise); totals over many windows keep only sums, so memory does not grow with
// the recording.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace sensorflow::gyro {

/// Count, mean and sum of squared deviations (Welford), NaNs skipped.
struct Moments {
    std::uint64_t count = 0;
    double mean = 0.0, m2 = 0.0, sum_squares = 0.0;

    void add(double x) {
        if (std::isnan(x)) return;
        ++count;
        const double delta = x - mean;
        mean += delta / static_cast<double>(count);
        m2 += delta * (x - mean);
        sum_squares += x * x;
    }
    double rms() const {
        return count ? std::sqrt(sum_squares / static_cast<double>(count))
                     : std::numeric_limits<double>::quiet_NaN();
    }
    double mean_or_nan() const { return count ? mean : std::numeric_limits<double>::quiet_NaN(); }
};

/// One error signal's windows: their means and the pooled deviations from them.
struct WindowTotals {
    std::uint64_t windows = 0;
    double sum_squared_means = 0.0, max_abs_mean = 0.0;
    double deviation_squares = 0.0;  ///< sum over windows of sum (x - window mean)^2
    double degrees_of_freedom = 0.0; ///< sum over windows of (count - 1)

    void add_window(const Moments& w) {
        if (w.count == 0) return;
        ++windows;
        sum_squared_means += w.mean * w.mean;
        max_abs_mean = std::max(max_abs_mean, std::abs(w.mean));
        deviation_squares += w.m2;
        degrees_of_freedom += static_cast<double>(w.count - 1);
    }
    /// The last, incomplete window of a segment: its deviations count for the noise (the pooled
    /// std is unbiased whatever a window's size), its mean does not (a shorter window's mean is
    /// noisier, and would weigh as much as a whole one's).
    void add_deviations(const Moments& w) {
        if (w.count < 2) return;
        deviation_squares += w.m2;
        degrees_of_freedom += static_cast<double>(w.count - 1);
    }
    void merge(const WindowTotals& o) {
        windows += o.windows;
        sum_squared_means += o.sum_squared_means;
        max_abs_mean = std::max(max_abs_mean, o.max_abs_mean);
        deviation_squares += o.deviation_squares;
        degrees_of_freedom += o.degrees_of_freedom;
    }

    static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    /// RMS of the window means: the slow part of the error.
    double rms_of_means() const {
        return windows ? std::sqrt(sum_squared_means / static_cast<double>(windows)) : nan;
    }
    double largest_abs_mean() const { return windows ? max_abs_mean : nan; }
    /// Pooled standard deviation within windows: the fast part, unbiased whatever the windows'
    /// sizes (each window's mean costs one degree of freedom).
    double pooled_std() const {
        return degrees_of_freedom > 0 ? std::sqrt(deviation_squares / degrees_of_freedom) : nan;
    }
};

} // namespace sensorflow::gyro
