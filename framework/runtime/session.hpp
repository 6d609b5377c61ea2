// The steps every command shares: find plugins, read a graph file, apply overrides, plan.
#pragma once

#include "runtime/plan.hpp"
#include "runtime/plugin_registry.hpp"

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace sensorflow::runtime {

struct GraphRequest {
    std::filesystem::path graph;
    std::vector<std::filesystem::path> includes; ///< --include parameter fragments
    PlanOptions options;
    /// Load the libraries a graph's plugin_path names (a graph file is then code); false
    /// refuses them with a located error (--no-graph-plugins, for graphs from strangers).
    bool graph_plugins = true;
    /// The graph's text, when it comes from a program rather than a file; `graph` then names it
    /// in messages, and relative paths in it are relative to `graph`'s folder.
    std::optional<std::string> text;
    /// Applied after includes and overrides, before planning: a program that hosts the runtime
    /// rewires the graph here (the Python module puts array inputs and outputs in); problems go to
    /// the Diagnostics and are reported with the planner's.
    std::function<void(GraphDocument&, Diagnostics&)> edit;
};

/// Loads the default search path and then `extra` folders or files (--plugin-path).
void load_plugins(PluginRegistry& registry, const std::vector<std::filesystem::path>& extra);

/// Reads, checks and plans a graph; the graph file's own plugin_path is loaded into `registry`
/// first. Throws GraphError with every problem found.
Plan prepare_graph(const GraphRequest& request, PluginRegistry& registry);

/// The same with a registry that is only read (safe from many threads at once): the graph's
/// plugin_path must have been loaded before, with load_graph_plugins.
Plan prepare_graph_readonly(const GraphRequest& request, const PluginRegistry& registry);

/// Loads a graph file's plugin_path into `registry`; problems (unreadable file, failing plugin)
/// are thrown as GraphError.
void load_graph_plugins(const std::filesystem::path& graph, PluginRegistry& registry,
                        bool allowed = true);

} // namespace sensorflow::runtime
