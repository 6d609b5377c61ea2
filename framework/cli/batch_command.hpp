// `sensorflow batch`: one graph over many inputs and parameter grids, on a thread pool.
#pragma once

#include "runtime/batch.hpp"
#include "runtime/plugin_registry.hpp"

#include <CLI/CLI.hpp>

#include <atomic>
#include <optional>
#include <string>
#include <vector>

namespace sensorflow::cli {

struct BatchOptions {
    std::string graph;
    std::vector<std::string> input_globs;
    std::string input_list;
    std::string bind;
    std::vector<std::string> sweeps;
    std::vector<std::string> overrides;
    std::vector<std::string> includes;
    std::optional<std::size_t> chunk_size;
    std::string output_dir = "batch-out";
    unsigned threads = 0;
    bool resume = false;
    bool quiet = false;
    bool strict = false;
    bool outputs_anywhere = false; ///< --allow-outside-out
    bool graph_plugins = true;     ///< false: --no-graph-plugins
};

CLI::App* add_batch_command(CLI::App& app, BatchOptions& options);

/// Returns the process exit code: 0 when every run completed, 1 when any failed, 130 when
/// interrupted. Throws runtime::BatchUsageError for a request that cannot work as written.
int run_batch_command(const BatchOptions& options, runtime::PluginRegistry& registry,
                      const std::atomic<bool>& stop);

} // namespace sensorflow::cli
