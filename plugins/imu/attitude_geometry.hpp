// What the attitude filters share before and between their updates: the first attitude from
// gravity (and the field), the field's reference in the level frame, and how much an
// accelerometer sample counts.
#pragma once

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace sensorflow::imu {

inline bool valid_vector(const Eigen::Vector3d& v) {
    return v.allFinite() && v.norm() > 0;
}

/// The body-to-level attitude that puts `accel` (the specific force, up at rest) on +z and,
/// when `mag` is valid, the field's horizontal part on +x (yaw 0 along it; else yaw 0 as is).
inline Eigen::Quaterniond initial_attitude(const Eigen::Vector3d& accel,
                                           const Eigen::Vector3d& mag) {
    Eigen::Quaterniond q =
        Eigen::Quaterniond::FromTwoVectors(accel.normalized(), Eigen::Vector3d::UnitZ());
    if (valid_vector(mag)) {
        const Eigen::Vector3d h = q * mag;
        q = Eigen::Quaterniond(
                Eigen::AngleAxisd(-std::atan2(h.y(), h.x()), Eigen::Vector3d::UnitZ())) *
            q;
    }
    return q.normalized();
}

/// The field's direction in the level frame, seen through attitude q, with its horizontal part
/// on +x: (|h_horizontal|, 0, h_z) of unit length.
inline Eigen::Vector3d field_reference(const Eigen::Quaterniond& q, const Eigen::Vector3d& mag) {
    const Eigen::Vector3d level = q * mag.normalized();
    return {std::hypot(level.x(), level.y()), 0.0, level.z()};
}

/// 1 at |a| = gravity, falling linearly to 0 at a relative deviation of `tolerance` (motion).
inline double accel_weight(const Eigen::Vector3d& accel, double gravity, double tolerance) {
    return std::max(0.0, 1.0 - std::abs(accel.norm() / gravity - 1.0) / tolerance);
}

} // namespace sensorflow::imu
