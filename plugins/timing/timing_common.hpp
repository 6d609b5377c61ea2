// Helpers shared by the timing blocks: the time of a sample on uniform or irregular streams, and
// short number formatting for printed lines.
#pragma once

#include <sensorflow/sdk.hpp>

#include <cmath>
#include <cstdio>
#include <string>

namespace sensorflow::timing {

/// The time of sample i of one input span: its timestamp on irregular streams, start + n / rate
/// on uniform ones (n = the sample's index in its stream, so no error accumulates).
class SampleClock {
public:
    SampleClock() = default;
    explicit SampleClock(const StreamInfo& s)
        : uniform_(s.is_uniform())
        , start_(s.start_time_s)
        , rate_(s.sample_rate_hz) {}

    bool uniform() const { return uniform_; }
    double time(const ProcessContext& ctx, std::size_t port, std::size_t i) const {
        if (!uniform_) return ctx.in_time(port)[i];
        return start_ + static_cast<double>(ctx.in_position(port) + i) / rate_;
    }

private:
    bool uniform_ = true;
    double start_ = 0.0, rate_ = 1.0;
};

/// printf-style %.*g of one number, for human-readable lines.
inline std::string num(double v, int digits = 6) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

/// Fixed decimals, for lines such as "z angle: 707.3 deg".
inline std::string fixed(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

} // namespace sensorflow::timing
