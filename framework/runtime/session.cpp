#include "runtime/session.hpp"

namespace sensorflow::runtime {

void load_plugins(PluginRegistry& registry, const std::vector<std::filesystem::path>& extra) {
    for (const auto& dir : default_plugin_path()) registry.load(dir, true);
    for (const auto& path : extra) registry.load(path, false);
}

Plan prepare_graph(const GraphRequest& request, PluginRegistry& registry) {
    Diagnostics problems;
    GraphDocument document = load_graph_document(request.graph, problems);
    if (!problems.empty())
        throw GraphError(std::move(problems)); // unreadable file: nothing else to check
    apply_includes(document, request.includes, problems);
    apply_overrides(document, request.options.overrides, problems);
    for (const auto& path : document.plugin_path) {
        const std::size_t failures = registry.failed().size();
        registry.load(path, false);
        for (std::size_t i = failures; i < registry.failed().size(); ++i)
            problems.error(document.graph_where, "plugin_path: '" +
                                                     registry.failed()[i].file.string() +
                                                     "': " + registry.failed()[i].reason);
    }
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

} // namespace sensorflow::runtime
