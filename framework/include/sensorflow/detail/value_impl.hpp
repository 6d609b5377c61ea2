// Inline definitions for value.hpp (kept apart so that the declarations read as documentation).
#pragma once

#include "sensorflow/errors.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

namespace sensorflow {

inline const char* Value::kind_name(Kind kind) {
    switch (kind) {
    case Kind::none: return "nothing";
    case Kind::boolean: return "a boolean";
    case Kind::integer: return "an integer";
    case Kind::real: return "a number";
    case Kind::string: return "a string";
    case Kind::array: return "an array";
    case Kind::table: return "a table";
    }
    return "?";
}

namespace detail {
[[noreturn]] inline void kind_mismatch(const Value& v, const char* wanted) {
    throw ConfigError(std::string("expected ") + wanted + ", found " + Value::kind_name(v.kind()) +
                          (v.is_none() ? "" : " (" + v.to_toml() + ")"),
                      v.where());
}
} // namespace detail

inline bool Value::as_bool() const {
    if (!is_bool()) detail::kind_mismatch(*this, "a boolean (true or false)");
    return std::get<bool>(data_);
}
inline std::int64_t Value::as_integer() const {
    if (!is_integer()) detail::kind_mismatch(*this, "an integer");
    return std::get<std::int64_t>(data_);
}
inline double Value::as_real() const {
    if (is_integer()) return static_cast<double>(std::get<std::int64_t>(data_));
    if (kind() != Kind::real) detail::kind_mismatch(*this, "a number");
    return std::get<double>(data_);
}
inline const std::string& Value::as_string() const {
    if (!is_string()) detail::kind_mismatch(*this, "a string");
    return std::get<std::string>(data_);
}
inline const Value::Array& Value::as_array() const {
    if (!is_array()) detail::kind_mismatch(*this, "an array");
    return std::get<Array>(data_);
}
inline const Value::Table& Value::as_table() const {
    if (!is_table()) detail::kind_mismatch(*this, "a table");
    return std::get<Table>(data_);
}
inline std::vector<double> Value::as_reals() const {
    if (is_number()) return {as_real()}; // a lone number is a list of one
    std::vector<double> out;
    for (const Value& v : as_array()) out.push_back(v.as_real());
    return out;
}
inline std::vector<std::vector<double>> Value::as_real_rows() const {
    std::vector<std::vector<double>> rows;
    for (const Value& row : as_array()) {
        rows.push_back(row.as_reals());
        if (rows.size() > 1 && rows.back().size() != rows.front().size())
            throw ConfigError("matrix rows differ in length: row 1 has " +
                                  std::to_string(rows.front().size()) + " entries, row " +
                                  std::to_string(rows.size()) + " has " +
                                  std::to_string(rows.back().size()),
                              row.where());
    }
    return rows;
}
inline const Value* Value::find(std::string_view key) const {
    if (!is_table()) return nullptr;
    for (const auto& [k, v] : std::get<Table>(data_))
        if (k == key) return &v;
    return nullptr;
}
inline const Value& Value::at(std::string_view key) const {
    if (const Value* v = find(key)) return *v;
    if (!is_table()) detail::kind_mismatch(*this, "a table");
    throw ConfigError("missing key '" + std::string(key) + "'", where_,
                      "add " + std::string(key) + " = ... to this table");
}

namespace detail {
inline std::string quote_toml(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\n': out += "\\n"; break;
        case '\t': out += "\\t"; break;
        default: out += c;
        }
    }
    return out + "\"";
}
inline std::string format_real(double v) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[32];
    auto res = std::to_chars(buf, buf + sizeof buf, v);
    std::string s(buf, res.ptr);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
}
} // namespace detail

inline std::string Value::to_toml() const {
    switch (kind()) {
    case Kind::none: return "<none>";
    case Kind::boolean: return as_bool() ? "true" : "false";
    case Kind::integer: return std::to_string(as_integer());
    case Kind::real: return detail::format_real(std::get<double>(data_));
    case Kind::string: return detail::quote_toml(as_string());
    case Kind::array: {
        std::string out = "[";
        for (const Value& v : as_array()) out += (out.size() > 1 ? ", " : "") + v.to_toml();
        return out + "]";
    }
    case Kind::table: {
        std::string out = "{ ";
        bool first = true;
        for (const auto& [k, v] : as_table()) {
            out += (first ? "" : ", ") + k + " = " + v.to_toml();
            first = false;
        }
        return out + " }";
    }
    }
    return {};
}

} // namespace sensorflow
