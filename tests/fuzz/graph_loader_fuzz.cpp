// Fuzz target: a graph file's text through the loader, the overrides and the planner (dry run,
// with this build's plugins: parameter checks and every block's start()). Any input must give a
// graph or located diagnostics; an escaping exception, a crash, a hang or a sanitizer report is
// a bug. Built with libFuzzer by scripts/fuzz.sh; the committed corpus is replayed by ctest.
#include "runtime/plan.hpp"
#include "runtime/session.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>

using namespace sensorflow::runtime;

namespace {

const PluginRegistry& plugins() {
    static PluginRegistry* registry = [] {
        auto* r = new PluginRegistry;
        const char* dir = std::getenv("SENSORFLOW_FUZZ_PLUGIN_DIR");
        load_plugins(*r, {dir ? dir : SENSORFLOW_FUZZ_PLUGIN_DIR});
        return r;
    }();
    return *registry;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    Diagnostics problems;
    GraphDocument doc = parse_graph_document(text, "fuzz.toml", problems);
    if (!problems.empty()) return 0;
    apply_overrides(doc, {"graph.chunk_size=64"}, problems);
    PlanOptions options;
    options.dry_run = true;
    options.output_dir = "fuzz-out";
    try {
        const Plan plan = build_plan(std::move(doc), plugins(), options);
        (void)plan;
    } catch (const GraphError&) {
    }
    return 0;
}
