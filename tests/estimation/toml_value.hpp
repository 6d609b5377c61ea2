// Test helper: parses TOML text with toml++ into a sensorflow::Value with source locations, the
// way graph files reach blocks (the runtime has its own loader; the tests must not depend on it).
#pragma once

#include <sensorflow/value.hpp>

#include <toml++/toml.h>

#include <string>
#include <string_view>

namespace sensorflow::test {

inline Value to_value(const toml::node& node, const std::string& file) {
    const auto& src = node.source();
    SourceLocation where{file, src.begin.line, src.begin.column};
    if (const auto* t = node.as_table()) {
        Value::Table out;
        for (const auto& [k, v] : *t) out.emplace_back(std::string(k.str()), to_value(v, file));
        return Value(std::move(out), where);
    }
    if (const auto* a = node.as_array()) {
        Value::Array out;
        for (const auto& v : *a) out.push_back(to_value(v, file));
        return Value(std::move(out), where);
    }
    if (const auto* v = node.as_integer()) return Value(static_cast<std::int64_t>(v->get()), where);
    if (const auto* v = node.as_floating_point()) return Value(v->get(), where);
    if (const auto* v = node.as_boolean()) return Value(v->get(), where);
    if (const auto* v = node.as_string()) return Value(v->get(), where);
    return Value();
}

/// The whole document as a table Value, or the sub-table at `key` when given.
inline Value parse_toml(std::string_view text, std::string_view key = {}) {
    const std::string file = "model.toml";
    toml::table doc = toml::parse(text, file);
    if (key.empty()) return to_value(doc, file);
    return to_value(*doc.get(key), file);
}

} // namespace sensorflow::test
