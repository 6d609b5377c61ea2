#include "runtime/session.hpp"

namespace sensorflow::runtime {

void load_plugins(PluginRegistry& registry, const std::vector<std::filesystem::path>& extra) {
    for (const auto& dir : default_plugin_path()) registry.load(dir, true);
    for (const auto& path : extra) registry.load(path, false);
}

Plan prepare_graph(const GraphRequest& request, PluginRegistry& registry) {
    Diagnostics problems;
    GraphDocument document = load_graph_document(request.graph, problems);
    if (!problems.empty()) throw GraphError(std::move(problems));
    apply_overrides(document, request.options.overrides, problems);
    for (const auto& path : document.plugin_path) {
        const std::size_t failures = registry.failed().size();
        registry.load(path, false);
        for (std::size_t i = failures; i < registry.failed().size(); ++i)
            problems.error(document.graph_where, "plugin_path: '" +
                                                     registry.failed()[i].file.string() +
                                                     "': " + registry.failed()[i].reason);
    }
    if (!problems.empty()) throw GraphError(std::move(problems));
    return build_plan(std::move(document), registry, request.options);
}

} // namespace sensorflow::runtime
