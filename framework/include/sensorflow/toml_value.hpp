// toml++ nodes to SDK values, keeping each value's file, line and column: how the runtime reads
// graph files, and how a block reads a parameter file someone else wrote (a model an
// identification sink wrote, say) so that its errors point into that file. Needs toml++
// (Debian libtomlplusplus-dev) on the include path; nothing else in the SDK does.
#pragma once

#include <sensorflow/value.hpp>

#include <toml++/toml.h>

#include <sstream>
#include <string>

namespace sensorflow {

inline SourceLocation location_of(const toml::source_region& region, const std::string& file) {
    return {file, static_cast<std::uint32_t>(region.begin.line),
            static_cast<std::uint32_t>(region.begin.column)};
}

/// Dates and times have no SDK kind: they come back as strings in their TOML spelling.
inline Value to_value(const toml::node& node, const std::string& file) {
    const SourceLocation where = location_of(node.source(), file);
    switch (node.type()) {
    case toml::node_type::boolean:
        return Value(node.as_boolean()->get(), where);
    case toml::node_type::integer:
        return Value(node.as_integer()->get(), where);
    case toml::node_type::floating_point:
        return Value(node.as_floating_point()->get(), where);
    case toml::node_type::string:
        return Value(node.as_string()->get(), where);
    case toml::node_type::array: {
        Value::Array items;
        for (const toml::node& item : *node.as_array()) items.push_back(to_value(item, file));
        return Value(std::move(items), where);
    }
    case toml::node_type::table: {
        Value::Table entries;
        for (auto&& [key, item] : *node.as_table())
            entries.emplace_back(std::string(key.str()), to_value(item, file));
        return Value(std::move(entries), where);
    }
    default: {
        std::ostringstream text;
        if (auto d = node.as_date())
            text << *d;
        else if (auto t = node.as_time())
            text << *t;
        else if (auto dt = node.as_date_time())
            text << *dt;
        return Value(text.str(), where);
    }
    }
}

} // namespace sensorflow
