// The identified white noise and random walk in the form visual-inertial calibration tools read:
// Kalibr's IMU noise model (imu.yaml: *_noise_density, *_random_walk, update_rate; SI units,
// continuous time) and imu_utils' (gyr_n / gyr_w, acc_n / acc_w, the same quantities), with
// the data-sheet forms (deg/sqrt(h), deg/h, deg/h/sqrt(h)) as comments.
//
//   noise density  = N, the angle (or velocity) random walk: rad/s/sqrt(Hz), m/s^2/sqrt(Hz)
//   random walk    = K, the rate random walk: rad/s^2/sqrt(Hz), m/s^3/sqrt(Hz)
//
// The file is flat `key: number` lines. Numbers are written as d.ddddddddddde-XX: YAML 1.1
// (PyYAML, which Kalibr uses) reads "1e-05" as a string, only a mantissa with a point and a
// signed exponent as a float.
#pragma once

#include <sensorflow/sdk.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace sensorflow::identification {

enum class ImuSensor { gyroscope, accelerometer };

/// The sensor and the factor to SI (rad/s or m/s^2) of a rate unit; nullopt when it is neither.
struct SiRate {
    ImuSensor sensor;
    double factor;
};
inline std::optional<SiRate> si_rate(const std::string& unit) {
    const double deg = std::numbers::pi / 180.0, g = 9.80665;
    if (unit == "rad/s") return SiRate{ImuSensor::gyroscope, 1.0};
    if (unit == "deg/s" || unit == "dps") return SiRate{ImuSensor::gyroscope, deg};
    if (unit == "mrad/s") return SiRate{ImuSensor::gyroscope, 1e-3};
    if (unit == "m/s^2" || unit == "m/s2") return SiRate{ImuSensor::accelerometer, 1.0};
    if (unit == "g") return SiRate{ImuSensor::accelerometer, g};
    if (unit == "mg") return SiRate{ImuSensor::accelerometer, 1e-3 * g};
    return std::nullopt;
}

inline std::string yaml_float(double v) {
    char text[64];
    std::snprintf(text, sizeof text, "%.10e", v);
    return text;
}

struct ExportedTerm {
    double value = 0.0;              ///< in the stream's unit
    std::optional<double> std_error; ///< in the stream's unit
};

/// The text of the export file. `white` is N, `walk` K, both in the stream's rate unit per
/// sqrt(Hz) and per sqrt(s); `unit` must pass si_rate.
inline std::string kalibr_yaml(const ExportedTerm& white, const ExportedTerm& walk,
                               const std::string& unit, double sample_rate_hz,
                               const std::vector<std::string>& comments) {
    const SiRate si = *si_rate(unit);
    const bool gyro = si.sensor == ImuSensor::gyroscope;
    const std::string kind = gyro ? "gyroscope" : "accelerometer";
    const std::string short_name = gyro ? "gyr" : "acc";
    const std::string rate_si = gyro ? "rad/s" : "m/s^2";
    const std::string walk_si = gyro ? "rad/s^2" : "m/s^3";
    auto plus_minus = [&](const ExportedTerm& t, double factor) {
        return t.std_error ? " +- " + yaml_float(*t.std_error * factor) : std::string();
    };
    std::string s;
    for (const std::string& c : comments) s += "# " + c + "\n";
    s += "# Kalibr IMU noise model (continuous time, SI): noise density = angle random walk N,\n";
    s += "# random walk = rate random walk K. Identified on " + unit + " samples at " +
         detail::format_real(sample_rate_hz) + " Hz.\n";
    s += "# " + kind + "_noise_density [" + rate_si + "/sqrt(Hz)]" + plus_minus(white, si.factor) +
         "\n";
    s += kind + "_noise_density: " + yaml_float(white.value * si.factor) + "\n";
    s += "# " + kind + "_random_walk [" + walk_si + "/sqrt(Hz)]" + plus_minus(walk, si.factor) +
         "\n";
    s += kind + "_random_walk: " + yaml_float(walk.value * si.factor) + "\n";
    s += "update_rate: " + yaml_float(sample_rate_hz) + "\n";
    s += "# imu_utils' names for the same two numbers\n";
    s += short_name + "_n: " + yaml_float(white.value * si.factor) + "\n";
    s += short_name + "_w: " + yaml_float(walk.value * si.factor) + "\n";
    if (gyro) {
        // Data-sheet forms of a gyro in deg: N in deg/sqrt(h), K in deg/h/sqrt(h).
        const double to_deg = si.factor * 180.0 / std::numbers::pi;
        s += "# data sheet: angle random walk " + detail::format_real(white.value * to_deg * 60.0) +
             " deg/sqrt(h), rate random walk " +
             detail::format_real(walk.value * to_deg * 3600.0 * 60.0) + " deg/h/sqrt(h)\n";
    } else {
        // Velocity random walk in m/s/sqrt(h), and in micro-g/sqrt(Hz).
        s += "# data sheet: velocity random walk " +
             detail::format_real(white.value * si.factor * 60.0) + " m/s/sqrt(h) (" +
             detail::format_real(white.value * si.factor / 9.80665 * 1e6) + " micro-g/sqrt(Hz))\n";
    }
    return s;
}

} // namespace sensorflow::identification
