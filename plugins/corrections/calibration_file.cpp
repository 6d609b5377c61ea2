#include "calibration_file.hpp"

#include <toml++/toml.h>

#include <cmath>

namespace sensorflow::corrections {
namespace {

SourceLocation at(const toml::source_region& r, const std::filesystem::path& file) {
    return {file.string(), static_cast<std::uint32_t>(r.begin.line),
            static_cast<std::uint32_t>(r.begin.column)};
}

std::vector<double> numbers(const toml::table& t, const char* key, const SourceLocation& table_at,
                            const std::filesystem::path& file, bool required, bool& present) {
    const toml::node* node = t.get(key);
    present = node != nullptr;
    if (!node) {
        if (required)
            throw ConfigError(std::string("calibration file has no '") + key + "'", table_at,
                              std::string("add ") + key +
                                  " = [c0, c1, ...] (coefficients of (T - "
                                  "t_ref_degc)^i)");
        return {};
    }
    const toml::array* a = node->as_array();
    if (!a || a->empty())
        throw ConfigError(std::string("calibration '") + key +
                              "' must be a non-empty array of numbers",
                          at(node->source(), file));
    std::vector<double> out;
    for (const toml::node& item : *a) {
        const auto v = item.value<double>();
        if (!v || !std::isfinite(*v))
            throw ConfigError(std::string("calibration '") + key +
                                  "' must hold finite numbers only",
                              at(item.source(), file));
        out.push_back(*v);
    }
    return out;
}

} // namespace

Calibration read_calibration(const std::filesystem::path& file, const SourceLocation& where) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec))
        throw ConfigError("calibration file '" + file.string() + "' does not exist", where,
                          "run the polyfit graph first (it writes the file), or fix the path");
    toml::table doc;
    try {
        doc = toml::parse_file(file.string());
    } catch (const toml::parse_error& e) {
        throw ConfigError("calibration file is not valid TOML: " + std::string(e.description()),
                          at(e.source(), file));
    }
    const SourceLocation file_at{file.string(), 1, 1};
    const toml::node* root = doc.get("temperature_calibration");
    if (!root || !root->is_table())
        throw ConfigError("calibration file has no [temperature_calibration] table", file_at,
                          "expected the TOML written by a polyfit sink");
    const toml::table& t = *root->as_table();
    const SourceLocation table_at = at(t.source(), file);
    Calibration c;

    const toml::node* tref = t.get("t_ref_degc");
    if (!tref)
        throw ConfigError("calibration file has no 't_ref_degc'", table_at,
                          "add t_ref_degc = ... (the temperature the polynomials are centred on)");
    const auto tref_value = tref->value<double>();
    if (!tref_value || !std::isfinite(*tref_value))
        throw ConfigError("calibration 't_ref_degc' must be a number", at(tref->source(), file));
    c.t_ref_degc = *tref_value;

    if (const toml::node* u = t.get("temperature_unit")) {
        const auto unit = u->value<std::string>();
        if (!unit || *unit != "degC")
            throw ConfigError("calibration temperature_unit is " +
                                  (unit ? "'" + *unit + "'" : std::string("not a string")) +
                                  "; temperature_correction works in degC",
                              at(u->source(), file),
                              "refit with the temperature in degC (unit_convert from K)");
    }
    if (const toml::node* u = t.get("signal_unit")) {
        const auto unit = u->value<std::string>();
        if (!unit)
            throw ConfigError("calibration signal_unit must be a string", at(u->source(), file));
        c.signal_unit = *unit;
    }
    bool present = false;
    c.offset = numbers(t, "offset", table_at, file, true, present);
    c.sensitivity = numbers(t, "sensitivity", table_at, file, false, present);
    if (!present) c.sensitivity = {1.0};
    if (c.sensitivity[0] == 0.0)
        throw ConfigError("calibration sensitivity is zero at t_ref_degc",
                          at(t.get("sensitivity")->source(), file));
    return c;
}

} // namespace sensorflow::corrections
