// The least-squares slope of a stream against its sample index, accumulated chunk by chunk in
// bounded memory: each chunk's sums are taken about the chunk's own centre and merged with Chan's
// pairwise update, so that long recordings with a large mean lose no precision to cancellation.
// The allan sink uses its sign for the rate ramp, whose Allan variance (R^2 tau^2 / 2) has none.
#pragma once

#include <cstddef>
#include <span>

namespace sensorflow::identification {

class LinearTrend {
public:
    /// Adds the next samples of the stream (indices continue from the previous call).
    void push(std::span<const double> x) {
        const auto m = static_cast<double>(x.size());
        if (x.empty()) return;
        double sum_x = 0.0, sum_jx = 0.0;
        for (std::size_t j = 0; j < x.size(); ++j) {
            sum_x += x[j];
            sum_jx += static_cast<double>(j) * x[j];
        }
        const double centre = 0.5 * (m - 1.0); // of the chunk's local indices 0 .. m-1
        const double mean_x = sum_x / m;
        const double c = sum_jx - m * centre * mean_x;          // sum (j - centre)(x - mean_x)
        const double m2 = m * (m * m - 1.0) / 12.0;             // sum (j - centre)^2
        const double mean_k = static_cast<double>(n_) + centre; // the chunk's centre index
        if (n_ == 0) {
            mean_k_ = mean_k;
            mean_x_ = mean_x;
            c_ = c;
            m2_ = m2;
        } else {
            const double n = static_cast<double>(n_), total = n + m;
            const double dk = mean_k - mean_k_, dx = mean_x - mean_x_;
            c_ += c + dk * dx * n * m / total;
            m2_ += m2 + dk * dk * n * m / total;
            mean_k_ += dk * m / total;
            mean_x_ += dx * m / total;
        }
        n_ += x.size();
    }
    /// Slope per sample; 0 with fewer than two samples.
    double slope_per_sample() const { return m2_ > 0.0 ? c_ / m2_ : 0.0; }
    std::size_t samples() const { return n_; }

private:
    std::size_t n_ = 0;
    double mean_k_ = 0.0, mean_x_ = 0.0, c_ = 0.0, m2_ = 0.0;
};

} // namespace sensorflow::identification
