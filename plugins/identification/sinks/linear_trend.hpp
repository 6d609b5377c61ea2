// The least-squares slope of a stream against its sample index, accumulated chunk by chunk in
// bounded memory: each chunk's sums are taken about the chunk's own centre and merged with Chan's
// pairwise update, so that long recordings with a large mean lose no precision to cancellation.
// The allan sink uses its sign for the rate ramp, whose Allan variance (R^2 tau^2 / 2) has none.
#pragma once

#include <cmath>
#include <cstddef>
#include <span>

namespace sensorflow::identification {

class LinearTrend {
public:
    /// Adds the next samples of the stream (indices continue from the previous call); missing
    /// (NaN) samples keep their index and are left out.
    void push(std::span<const double> x) {
        if (x.empty()) return;
        double count = 0.0, sum_j = 0.0, sum_x = 0.0;
        for (std::size_t j = 0; j < x.size(); ++j)
            if (!std::isnan(x[j])) {
                count += 1.0;
                sum_j += static_cast<double>(j);
                sum_x += x[j];
            }
        const std::size_t first = index_;
        index_ += x.size();
        if (count == 0.0) return;
        const double centre = sum_j / count, mean_x = sum_x / count; // of the valid samples
        double c = 0.0, m2 = 0.0; // sum (j - centre)(x - mean_x), sum (j - centre)^2
        for (std::size_t j = 0; j < x.size(); ++j)
            if (!std::isnan(x[j])) {
                const double dj = static_cast<double>(j) - centre;
                c += dj * (x[j] - mean_x);
                m2 += dj * dj;
            }
        const double mean_k = static_cast<double>(first) + centre;
        if (n_ == 0) {
            mean_k_ = mean_k;
            mean_x_ = mean_x;
            c_ = c;
            m2_ = m2;
        } else {
            const double n = static_cast<double>(n_), total = n + count;
            const double dk = mean_k - mean_k_, dx = mean_x - mean_x_;
            c_ += c + dk * dx * n * count / total;
            m2_ += m2 + dk * dk * n * count / total;
            mean_k_ += dk * count / total;
            mean_x_ += dx * count / total;
        }
        n_ += static_cast<std::size_t>(count);
    }
    /// Slope per sample; 0 with fewer than two samples.
    double slope_per_sample() const { return m2_ > 0.0 ? c_ / m2_ : 0.0; }
    std::size_t samples() const { return n_; }

private:
    std::size_t n_ = 0, index_ = 0; // valid samples; samples
    double mean_k_ = 0.0, mean_x_ = 0.0, c_ = 0.0, m2_ = 0.0;
};

} // namespace sensorflow::identification
