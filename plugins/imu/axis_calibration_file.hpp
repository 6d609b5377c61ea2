// The 3-axis calibration file: written by `sphere_fit`, read by `axis_correction`. A TOML
// snippet,
//
//   [axis_calibration]
//   unit = "g"                      # the input's unit (the output's too)
//   bias = [bx, by, bz]             # b, in unit
//   matrix = [[m11, 0, 0], [m21, m22, 0], [m31, m32, m33]]   # M: corrected = M (raw - b)
//   ... plus standard errors and the fit's figures, for the record.
//
// M lower triangular is the usual error model T K of a sensor's axes (imu_tk, Tedaldi et al.
// 2014): per-axis scale K and the non-orthogonality T of its axes, fixed to the frame of the
// first axis and the plane of the first two (a rotation of the whole triad is the axis_map
// block's business, not a calibration's).
#pragma once

#include <sensorflow/sdk.hpp>

#include <array>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace sensorflow::imu {

struct AxisCalibration {
    std::string unit; ///< empty: not stated
    std::array<double, 3> bias{};
    std::array<std::array<double, 3>, 3> matrix{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
};

/// Reads and checks a calibration file; errors are ConfigErrors at the offending place in the
/// file, or at `where` (the graph parameter) when it cannot be read.
AxisCalibration read_axis_calibration(const std::filesystem::path& file,
                                      const SourceLocation& where);

/// The calibration file named by parameter `key`, for an input in `input_unit`: a file stating
/// another unit is an error at the parameter (both must be stated to be compared).
AxisCalibration read_axis_calibration_for(const Parameters& params, const std::string& key,
                                          const std::string& input_unit);

/// A fit's record beside the calibration: keys written after it, e.g. {"bias_std", [..]}.
using CalibrationRecord = std::vector<std::pair<std::string, Value>>;

/// A 3x3 matrix as a TOML value (a list of rows).
Value matrix_value(const std::array<std::array<double, 3>, 3>& m);

/// The file's text: who wrote it and the run's provenance as comments, then the calibration and
/// the record, so that every fit writes the one format read_axis_calibration reads.
std::string axis_calibration_text(const std::string& writer, const std::string& provenance,
                                  const AxisCalibration& calibration,
                                  const CalibrationRecord& record);

} // namespace sensorflow::imu
