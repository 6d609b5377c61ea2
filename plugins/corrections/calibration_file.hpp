// The temperature calibration file: written by the `polyfit` sink, read by
// `temperature_correction`. A TOML snippet,
//
//   [temperature_calibration]
//   t_ref_degc = 30.0            # b and k are polynomials in (T - t_ref_degc)
//   temperature_unit = "degC"
//   signal_unit = "deg/s"
//   offset = [0.5, 0.01, 5e-4]   # b_i in signal_unit / degC^i
//   sensitivity = [1.0]          # k_i in 1 / degC^i (optional: k = 1)
//   ... plus standard errors, residual RMS and the order-selection table, for the record.
#pragma once

#include <sensorflow/sdk.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace sensorflow::corrections {

struct Calibration {
    double t_ref_degc = 25.0;
    std::string signal_unit; ///< empty: not stated
    std::vector<double> offset{0.0};
    std::vector<double> sensitivity{1.0};
};

/// Reads and checks a calibration file. Errors (unreadable, malformed TOML, missing or mistyped
/// key, wrong temperature unit, empty coefficient lists) are ConfigErrors at the offending place
/// in the calibration file, or at `where` (the graph parameter) when the file cannot be read.
Calibration read_calibration(const std::filesystem::path& file, const SourceLocation& where);

/// b(T) or k(T): sum c_i (T - t_ref)^i by Horner's rule.
inline double polynomial_value(const std::vector<double>& c, double x) {
    double y = 0.0;
    for (std::size_t i = c.size(); i-- > 0;) y = y * x + c[i];
    return y;
}

} // namespace sensorflow::corrections
