#include "runtime/session.hpp"

namespace sensorflow::runtime {

void load_plugins(PluginRegistry& registry, const std::vector<std::filesystem::path>& extra) {
    for (const auto& dir : default_plugin_path()) registry.load(dir, true);
    for (const auto& path : extra) registry.load(path, false);
}

namespace {

void load_document_plugins(const GraphDocument& document, PluginRegistry& registry,
                           Diagnostics& problems) {
    for (const auto& path : document.plugin_path) {
        const std::size_t failures = registry.failed().size();
        registry.load(path, false);
        for (std::size_t i = failures; i < registry.failed().size(); ++i)
            problems.error(document.graph_where, "plugin_path: '" +
                                                     registry.failed()[i].file.string() +
                                                     "': " + registry.failed()[i].reason);
    }
}

Plan prepare(const GraphRequest& request, PluginRegistry* loader, const PluginRegistry& registry) {
    Diagnostics problems;
    GraphDocument document = load_graph_document(request.graph, problems);
    if (!problems.empty())
        throw GraphError(std::move(problems)); // unreadable file: nothing else to check
    apply_includes(document, request.includes, problems);
    apply_overrides(document, request.options.overrides, problems);
    if (loader) load_document_plugins(document, *loader, problems);
    // Override and plugin problems are reported together with everything the planner finds.
    try {
        Plan plan = build_plan(std::move(document), registry, request.options);
        if (!problems.empty()) throw GraphError(std::move(problems));
        return plan;
    } catch (const GraphError& e) {
        if (problems.empty()) throw;
        for (const Diagnostic& d : e.diagnostics().items())
            problems.error(d.where, d.message, d.hint);
        throw GraphError(std::move(problems));
    }
}

} // namespace

Plan prepare_graph(const GraphRequest& request, PluginRegistry& registry) {
    return prepare(request, &registry, registry);
}

Plan prepare_graph_readonly(const GraphRequest& request, const PluginRegistry& registry) {
    return prepare(request, nullptr, registry);
}

void load_graph_plugins(const std::filesystem::path& graph, PluginRegistry& registry) {
    Diagnostics problems;
    const GraphDocument document = load_graph_document(graph, problems);
    if (problems.empty()) load_document_plugins(document, registry, problems);
    if (!problems.empty()) throw GraphError(std::move(problems));
}

} // namespace sensorflow::runtime
