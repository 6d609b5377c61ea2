// JSON outputs. Every JSON file sensorflow writes goes through nlohmann::json (Debian's
// nlohmann-json3-dev), so it is valid whatever a string holds: quotes and control characters
// in units, names or messages are escaped, and bytes that are not UTF-8 are replaced.
//
// Numbers that are not finite have no JSON spelling. They are written as null, and the object
// that holds them gets a "non_finite" member naming each such key with "nan", "inf" or "-inf":
//     {"mean": 1.5, "std": null, "non_finite": {"std": "nan"}}
// (a NaN figure is one the input does not define, e.g. the deviation of a single sample).
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <string_view>

namespace sensorflow {

/// An object keeps its keys in the order they were set.
using Json = nlohmann::ordered_json;

/// obj[key] = v; a non-finite v becomes null and is named in obj["non_finite"].
inline void set_number(Json& obj, std::string_view key, double v) {
    const std::string k(key);
    if (std::isfinite(v)) {
        obj[k] = v;
        return;
    }
    obj[k] = nullptr;
    obj["non_finite"][k] = std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
}

/// The document's text: indented by `indent` spaces (-1: one line), newline-terminated.
inline std::string json_text(const Json& doc, int indent = 2) {
    return doc.dump(indent, ' ', false, Json::error_handler_t::replace) + "\n";
}

} // namespace sensorflow
