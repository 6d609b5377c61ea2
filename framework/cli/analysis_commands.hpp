// Commands that look at things without producing outputs: `inspect` (how a recording was
// sampled) and `response` (a filter block's frequency response, without running data).
#pragma once

#include "runtime/plugin_registry.hpp"

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace sensorflow::cli {

struct InspectOptions {
    std::string file;
    std::string time_column;
    std::string time_unit = "s";
    double gap_factor = 3.0;
};

struct ResponseOptions {
    std::string graph;
    std::string block;
    std::vector<std::string> overrides;
    std::vector<double> frequencies;
    std::optional<double> from_hz, to_hz;
    unsigned points = 50;
};

CLI::App* add_inspect_command(CLI::App& app, InspectOptions& options);
CLI::App* add_response_command(CLI::App& app, ResponseOptions& options);

/// Both throw runtime::GraphError / std::exception like the other commands; they return 0.
int run_inspect_command(const InspectOptions& options, const runtime::PluginRegistry& registry);
int run_response_command(const ResponseOptions& options, runtime::PluginRegistry& registry);

} // namespace sensorflow::cli
