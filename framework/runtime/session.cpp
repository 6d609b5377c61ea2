#include "runtime/session.hpp"

#include <optional>

namespace sensorflow::runtime {

void load_plugins(PluginRegistry& registry, const std::vector<std::filesystem::path>& extra) {
    for (const auto& dir : default_plugin_path()) registry.load(dir, true);
    for (const auto& path : extra) registry.load(path, false);
}

namespace {

// A graph's plugin_path is code the graph runs: loaded only when the user allows it.
void load_document_plugins(const GraphDocument& document, PluginRegistry& registry, bool allowed,
                           Diagnostics& problems) {
    for (std::size_t k = 0; k < document.plugin_path.size(); ++k) {
        const SourceLocation& where = document.plugin_path_where[k];
        if (!allowed) {
            problems.error(where,
                           "the graph loads plugin code from '" + document.plugin_path[k].string() +
                               "', and graph plugins are refused (--no-graph-plugins)",
                           "install the plugin and pass it with --plugin-path if you trust it");
            continue;
        }
        const std::size_t failures = registry.failed().size();
        registry.load(document.plugin_path[k], false);
        for (std::size_t i = failures; i < registry.failed().size(); ++i)
            problems.error(where, "plugin_path: '" + registry.failed()[i].file.string() +
                                      "': " + registry.failed()[i].reason);
    }
}

// A graph that reads another's output says so (graph.prerequisite) where it fails for that.
Diagnostics with_prerequisite(const Diagnostics& problems, const std::string& prerequisite) {
    if (prerequisite.empty()) return problems;
    Diagnostics out;
    for (const Diagnostic& d : problems.items()) {
        const bool missing_file = d.message.find("not found") != std::string::npos;
        out.error(d.where, d.message,
                  missing_file || d.hint.empty()
                      ? "this graph needs another's output first: " + prerequisite
                      : d.hint);
    }
    return out;
}

Plan prepare(const GraphRequest& request, PluginRegistry* loader, const PluginRegistry& registry) {
    Diagnostics problems;
    GraphDocument document = request.text
                                 ? parse_graph_document(*request.text, request.graph, problems)
                                 : load_graph_document(request.graph, problems);
    if (!problems.empty())
        throw GraphError(std::move(problems)); // unreadable file: nothing else to check
    const std::string prerequisite = document.prerequisite;
    apply_includes(document, request.includes, problems);
    apply_overrides(document, request.options.overrides, problems);
    if (loader) load_document_plugins(document, *loader, request.graph_plugins, problems);
    if (request.edit) request.edit(document, problems);
    // Override and plugin problems are reported together with everything the planner finds.
    std::optional<Plan> plan;
    try {
        plan.emplace(build_plan(std::move(document), registry, request.options));
    } catch (const GraphError& e) {
        for (const Diagnostic& d : e.diagnostics().items())
            problems.error(d.where, d.message, d.hint);
    }
    if (!problems.empty()) throw GraphError(with_prerequisite(problems, prerequisite));
    return std::move(*plan);
}

} // namespace

Plan prepare_graph(const GraphRequest& request, PluginRegistry& registry) {
    return prepare(request, &registry, registry);
}

Plan prepare_graph_readonly(const GraphRequest& request, const PluginRegistry& registry) {
    return prepare(request, nullptr, registry);
}

void load_graph_plugins(const std::filesystem::path& graph, PluginRegistry& registry,
                        bool allowed) {
    Diagnostics problems;
    const GraphDocument document = load_graph_document(graph, problems);
    if (problems.empty()) load_document_plugins(document, registry, allowed, problems);
    if (!problems.empty()) throw GraphError(std::move(problems));
}

} // namespace sensorflow::runtime
