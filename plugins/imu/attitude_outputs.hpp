// What attitude blocks write: the quaternion (w, x, y, z, body to the local level frame: x and y
// level, z up), roll/pitch/yaw in degrees (Z-Y-X Tait-Bryan angles of that rotation), and the
// yaw unwrapped (continuous through +-180 deg, so that two turns read 720 deg).
#pragma once

#include <sensorflow/sdk.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

namespace sensorflow::imu {

inline void declare_attitude_outputs(StartContext& ctx, std::size_t quaternion, std::size_t euler,
                                     std::size_t yaw) {
    const StreamInfo base = ctx.input(0);
    const char* q_names[] = {"w", "x", "y", "z"};
    for (std::size_t c = 0; c < 4; ++c) {
        StreamInfo& s = ctx.output(quaternion, c);
        s = base;
        s.channel = q_names[c];
        s.unit.clear();
        s.name = ctx.instance_name() + ".quaternion";
    }
    const char* e_names[] = {"roll", "pitch", "yaw"};
    for (std::size_t c = 0; c < 3; ++c) {
        StreamInfo& s = ctx.output(euler, c);
        s = base;
        s.channel = e_names[c];
        s.unit = "deg";
        s.name = ctx.instance_name() + ".euler";
    }
    StreamInfo& y = ctx.output(yaw);
    y = base;
    y.channel.clear();
    y.unit = "deg";
    y.name = ctx.instance_name() + ".yaw_unwrapped";
}

/// Writes sample i of the attitude outputs; `unwrapped` carries the continuous yaw along.
inline void write_attitude(ProcessContext& ctx, std::size_t quaternion, std::size_t euler,
                           std::size_t yaw, std::size_t i, const Eigen::Quaterniond* q,
                           double& unwrapped, bool& have_yaw) {
    if (!q) {
        for (std::size_t c = 0; c < 4; ++c) ctx.out(quaternion, c)[i] = missing_sample;
        for (std::size_t c = 0; c < 3; ++c) ctx.out(euler, c)[i] = missing_sample;
        ctx.out(yaw)[i] = missing_sample;
        return;
    }
    const double w = q->w(), x = q->x(), y = q->y(), z = q->z();
    ctx.out(quaternion, 0)[i] = w;
    ctx.out(quaternion, 1)[i] = x;
    ctx.out(quaternion, 2)[i] = y;
    ctx.out(quaternion, 3)[i] = z;
    constexpr double deg = 180.0 / std::numbers::pi;
    const double roll = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
    const double pitch = std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0));
    const double heading = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)) * deg;
    ctx.out(euler, 0)[i] = roll * deg;
    ctx.out(euler, 1)[i] = pitch * deg;
    ctx.out(euler, 2)[i] = heading;
    if (!have_yaw) {
        unwrapped = heading;
        have_yaw = true;
    } else {
        unwrapped += std::remainder(heading - unwrapped, 360.0);
    }
    ctx.out(yaw)[i] = unwrapped;
}

} // namespace sensorflow::imu
