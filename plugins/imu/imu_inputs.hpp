// What the 3-axis blocks read from their inputs alike: the gyro's unit as a factor to rad/s, each
// sample's time (uniform or timestamped), a sample of a 3-channel input as a vector.
#pragma once

#include <sensorflow/sdk.hpp>

#include <Eigen/Core>

#include <numbers>

namespace sensorflow::imu {

/// rad/s per unit of input `port` (deg/s, rad/s; no unit: deg/s); ConfigError otherwise.
inline double radians_per_second(const StartContext& ctx, std::size_t port, const char* type) {
    const std::string& unit = ctx.input(port).unit;
    if (unit == "deg/s" || unit.empty()) return std::numbers::pi / 180.0;
    if (unit == "rad/s") return 1.0;
    throw ConfigError("the gyro input is in " + unit + "; " + type + " takes deg/s or rad/s",
                      ctx.params().block_location(), "convert it with unit_convert");
}

/// The time of sample i of the first input, for uniform and timestamped streams alike.
struct SampleClock {
    bool uniform = true;
    double period = 0.0, t0 = 0.0;

    static SampleClock of(const StreamInfo& s) {
        return {s.is_uniform(), s.sample_period_s(), s.start_time_s};
    }
    double at(const ProcessContext& ctx, std::size_t i) const {
        return uniform ? t0 + static_cast<double>(ctx.in_position(0) + i) * period
                       : ctx.in_time(0)[i];
    }
};

/// Sample i of 3-channel input `port`.
inline Eigen::Vector3d sample3(const ProcessContext& ctx, std::size_t port, std::size_t i) {
    return {ctx.in(port, 0)[i], ctx.in(port, 1)[i], ctx.in(port, 2)[i]};
}

} // namespace sensorflow::imu
