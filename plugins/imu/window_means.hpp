// The points of the calibration fits: means of a few channels over consecutive windows of a fixed
// sample count, with each channel's variance in the window (a static window is one whose largest
// variance is small, imu_tk's detection of static intervals), kept in bounded memory.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sensorflow::imu {

template <std::size_t Channels>
class WindowMeans {
public:
    explicit WindowMeans(std::size_t length = 1)
        : length_(std::max<std::size_t>(1, length)) {}

    /// Adds one sample (a NaN makes the window invalid); true when it closed a window, whose
    /// figures stay readable until the next add().
    bool add(const std::array<double, Channels>& v) {
        if (count_ == 0) {
            sum_.fill(0.0);
            sum_sq_.fill(0.0);
            valid_ = true;
        }
        for (std::size_t c = 0; c < Channels; ++c) {
            valid_ = valid_ && std::isfinite(v[c]);
            sum_[c] += v[c];
            sum_sq_[c] += v[c] * v[c];
        }
        if (++count_ < length_) return false;
        count_ = 0;
        return true;
    }
    bool valid() const { return valid_; }
    double mean(std::size_t c) const { return sum_[c] / static_cast<double>(length_); }
    /// The largest variance of channels [first, first + count) in the closed window.
    double largest_variance(std::size_t first, std::size_t count) const {
        double largest = 0.0;
        for (std::size_t c = first; c < first + count; ++c)
            largest =
                std::max(largest, sum_sq_[c] / static_cast<double>(length_) - mean(c) * mean(c));
        return largest;
    }

private:
    std::size_t length_, count_ = 0;
    bool valid_ = true;
    std::array<double, Channels> sum_{}, sum_sq_{};
};

/// At most `max_points` of the points offered: past it every other point is dropped and from then
/// on only every 2^k-th offered point is kept, so the kept ones stay spread over the recording.
template <class Point>
class ThinnedPoints {
public:
    explicit ThinnedPoints(std::size_t max_points = 100000)
        : max_(max_points) {}
    void offer(const Point& p) {
        if (offered_++ % stride_ != 0) return;
        points_.push_back(p);
        if (points_.size() <= max_) return;
        for (std::size_t k = 0; 2 * k < points_.size(); ++k) points_[k] = points_[2 * k];
        points_.resize((points_.size() + 1) / 2);
        stride_ *= 2;
    }
    const std::vector<Point>& points() const { return points_; }

private:
    std::size_t max_;
    std::uint64_t offered_ = 0, stride_ = 1;
    std::vector<Point> points_;
};

} // namespace sensorflow::imu
