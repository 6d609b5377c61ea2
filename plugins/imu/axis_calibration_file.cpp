#include "axis_calibration_file.hpp"

#include <toml++/toml.h>

#include <cmath>

namespace sensorflow::imu {
namespace {

SourceLocation at(const toml::source_region& r, const std::filesystem::path& file) {
    return {file.string(), static_cast<std::uint32_t>(r.begin.line),
            static_cast<std::uint32_t>(r.begin.column)};
}

std::array<double, 3> triple(const toml::node& node, const std::string& what,
                             const std::filesystem::path& file) {
    const toml::array* a = node.as_array();
    if (!a || a->size() != 3)
        throw ConfigError("calibration '" + what + "' must be a list of three numbers",
                          at(node.source(), file));
    std::array<double, 3> out{};
    for (std::size_t i = 0; i < 3; ++i) {
        const auto v = (*a)[i].value<double>();
        if (!v || !std::isfinite(*v))
            throw ConfigError("calibration '" + what + "' must hold finite numbers only",
                              at((*a)[i].source(), file));
        out[i] = *v;
    }
    return out;
}

} // namespace

AxisCalibration read_axis_calibration(const std::filesystem::path& file,
                                      const SourceLocation& where) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec))
        throw ConfigError("calibration file '" + file.string() + "' does not exist", where,
                          "run the sphere_fit graph first (it writes the file), or fix the path");
    toml::table doc;
    try {
        doc = toml::parse_file(file.string());
    } catch (const toml::parse_error& e) {
        throw ConfigError("calibration file is not valid TOML: " + std::string(e.description()),
                          at(e.source(), file));
    }
    const toml::table* table = doc["axis_calibration"].as_table();
    if (!table)
        throw ConfigError("calibration file has no [axis_calibration] table",
                          SourceLocation{file.string(), 1, 1},
                          "is it a file written by sphere_fit?");
    const SourceLocation table_at = at(table->source(), file);
    AxisCalibration cal;
    if (const auto unit = (*table)["unit"].value<std::string>()) cal.unit = *unit;
    const toml::node* bias = table->get("bias");
    const toml::node* matrix = table->get("matrix");
    if (!bias || !matrix)
        throw ConfigError(std::string("calibration file has no '") + (bias ? "matrix" : "bias") +
                              "'",
                          table_at, "bias = [bx, by, bz] and matrix = [[...], [...], [...]]");
    cal.bias = triple(*bias, "bias", file);
    const toml::array* rows = matrix->as_array();
    if (!rows || rows->size() != 3)
        throw ConfigError("calibration 'matrix' must be three rows of three numbers",
                          at(matrix->source(), file));
    for (std::size_t i = 0; i < 3; ++i) cal.matrix[i] = triple((*rows)[i], "matrix", file);
    return cal;
}

AxisCalibration read_axis_calibration_for(const Parameters& params, const std::string& key,
                                          const std::string& input_unit) {
    AxisCalibration c = read_axis_calibration(params.string(key), params.where(key));
    if (!c.unit.empty() && !input_unit.empty() && input_unit != c.unit)
        params.fail(key,
                    "the calibration is for a signal in " + c.unit + " but the input is in " +
                        input_unit,
                    "convert the input with unit_convert, or use the matching calibration");
    return c;
}

Value matrix_value(const std::array<std::array<double, 3>, 3>& m) {
    Value::Array rows;
    for (const auto& r : m) rows.emplace_back(Value::Array{r[0], r[1], r[2]});
    return Value(std::move(rows));
}

std::string axis_calibration_text(const std::string& writer, const std::string& provenance,
                                  const AxisCalibration& calibration,
                                  const CalibrationRecord& record) {
    const auto& b = calibration.bias;
    std::string text = "# written by sensorflow " + writer + ": corrected = matrix (raw - bias)\n";
    text += "# " + provenance + "\n[axis_calibration]\n";
    text += "unit = " + Value(calibration.unit).to_toml() + "\n";
    text += "bias = " + Value(Value::Array{b[0], b[1], b[2]}).to_toml() + "\n";
    text += "matrix = " + matrix_value(calibration.matrix).to_toml() + "\n";
    for (const auto& [key, value] : record) text += key + " = " + value.to_toml() + "\n";
    return text;
}

} // namespace sensorflow::imu
