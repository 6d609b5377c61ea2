// toml++ nodes to SDK values, keeping each value's file, line and column.
#pragma once

#include <sensorflow/value.hpp>

#include <toml++/toml.h>

namespace sensorflow::runtime {

SourceLocation location_of(const toml::source_region& region, const std::string& file);

/// Dates and times have no SDK kind: they come back as strings in their TOML spelling.
Value to_value(const toml::node& node, const std::string& file);

} // namespace sensorflow::runtime
