// Runs graphs written inline in tests against the plugins of this build.
#pragma once

#include "runtime/executor.hpp"
#include "runtime/session.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace sensorflow::testing {

runtime::PluginRegistry& built_plugins();

/// A fresh empty folder under the system temp dir, removed at exit.
std::filesystem::path temp_folder();

std::filesystem::path write_file(const std::filesystem::path& path, const std::string& text);

/// A file's whole content (empty when it cannot be read).
std::string file_text(const std::filesystem::path& file);

struct GraphOutcome {
    bool valid = false;
    runtime::Diagnostics diagnostics;
    runtime::RunResult result;
    std::string error; ///< run-time failure message
};

/// Validates (and unless dry, runs) a graph given as TOML text, written to `name` in a temp folder.
GraphOutcome run_graph(const std::string& toml, const std::vector<std::string>& overrides = {},
                       std::size_t chunk_size = 0, bool dry_run = false,
                       const std::filesystem::path& folder = {});

/// Validates and runs a graph file, outputs under `out`, with --set overrides and a chunk size
/// (0: the graph's).
GraphOutcome run_graph_file(const std::filesystem::path& graph, const std::filesystem::path& out,
                            const std::vector<std::string>& overrides = {},
                            std::size_t chunk_size = 0);

/// Validates and runs (unless request.options.dry_run) any request.
GraphOutcome run_graph_request(const runtime::GraphRequest& request);

/// The diagnostics of a graph that must be invalid.
runtime::Diagnostics graph_errors(const std::string& toml,
                                  const std::vector<std::string>& overrides = {});

/// The figure `name` reported by block `block`; NaN when absent.
double figure(const runtime::RunResult& r, const std::string& block, const std::string& name);

std::vector<std::vector<double>> read_csv_numbers(const std::filesystem::path& file);

} // namespace sensorflow::testing
