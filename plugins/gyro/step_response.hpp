// The response of an estimate to one step of the truth, followed sample by sample from the first
// sample at the new level: 10-90% rise time, settling time into a band around the new truth
// level, overshoot beyond it. The state is a few numbers, whatever the length followed.
//
// The estimate is normalized as s = (estimate - from) / (to - from), so that every figure is in
// fractions of the true step whatever its sign and size. Crossing times are interpolated linearly
// between samples after the step, never across it: an estimate that is already past a level at the
// step's first sample crossed it at the step (a raw measurement has rise and settling time 0).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace sensorflow::gyro {

struct StepFigures {
    double time_s = 0.0;            ///< time of the first sample at the new level
    double from = 0.0, to = 0.0;    ///< truth before and after
    double rise_time_s = 0.0;       ///< 10% to 90% of the step; NaN when 90% was never reached
    double settling_time_s = 0.0;   ///< from the step into the band for good; NaN if not settled
    double overshoot_percent = 0.0; ///< peak beyond `to`, % of the step; 0 without overshoot
    double followed_s = 0.0;        ///< how long the response was followed
    double rms_error = std::numeric_limits<double>::quiet_NaN(); ///< around the step (metrics)
};

class StepResponse {
public:
    StepResponse() = default;
    StepResponse(double time_s, double from, double to, double dt, double band)
        : dt_(dt)
        , band_(band) {
        figures_.time_s = time_s;
        figures_.from = from;
        figures_.to = to;
    }

    /// The next estimate sample, in order from the step's first sample on; NaN for a missing one.
    void add(double estimate) {
        const double t = figures_.time_s + static_cast<double>(count_) * dt_;
        ++count_;
        const double s = (estimate - figures_.from) / (figures_.to - figures_.from);
        if (std::isnan(s)) {
            prev_s_ = nan;
            return;
        }
        peak_ = std::max(peak_, s);
        cross(t, s, 0.1, t10_);
        cross(t, s, 0.9, t90_);
        const double distance = std::abs(s - 1.0);
        if (distance > band_) {
            entered_ = nan;
        } else if (std::isnan(entered_)) {
            const double prev = std::isnan(prev_s_) ? nan : std::abs(prev_s_ - 1.0);
            entered_ = std::isnan(prev) ? t : t - dt_ + (prev - band_) / (prev - distance) * dt_;
        }
        prev_s_ = s;
    }

    std::uint64_t samples() const { return count_; }

    StepFigures result() const {
        StepFigures f = figures_;
        f.rise_time_s = std::isnan(t90_) ? nan : t90_ - t10_;
        f.settling_time_s = std::isnan(entered_) ? nan : entered_ - figures_.time_s;
        f.overshoot_percent = peak_ > 1.0 ? 100.0 * (peak_ - 1.0) : 0.0;
        f.followed_s = static_cast<double>(count_) * dt_;
        return f;
    }

private:
    static constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    // First time s reaches `level`, interpolated from the previous sample after the step.
    void cross(double t, double s, double level, double& at) const {
        if (!std::isnan(at) || s < level) return;
        at = std::isnan(prev_s_) ? t : t - dt_ + (level - prev_s_) / (s - prev_s_) * dt_;
    }

    StepFigures figures_;
    double dt_ = 1.0, band_ = 0.01;
    std::uint64_t count_ = 0;
    double prev_s_ = nan, t10_ = nan, t90_ = nan, entered_ = nan;
    double peak_ = -std::numeric_limits<double>::infinity();
};

} // namespace sensorflow::gyro
