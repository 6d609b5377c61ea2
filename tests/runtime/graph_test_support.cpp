#include "graph_test_support.hpp"

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

namespace sensorflow::testing {

namespace fs = std::filesystem;

runtime::PluginRegistry& built_plugins() {
    static runtime::PluginRegistry registry;
    static const bool loaded = [] {
        registry.load(SENSORFLOW_TEST_PLUGIN_DIR);
        registry.load(SENSORFLOW_PROBE_PLUGIN_DIR);
        return true;
    }();
    (void)loaded;
    return registry;
}

namespace {
struct TempRoot {
    fs::path path;
    TempRoot() {
        std::random_device rd;
        path = fs::temp_directory_path() / ("sensorflow-test-" + std::to_string(rd()));
        fs::create_directories(path);
    }
    ~TempRoot() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};
} // namespace

fs::path temp_folder() {
    static TempRoot root;
    static int counter = 0;
    fs::path p = root.path / std::to_string(++counter);
    fs::create_directories(p);
    return p;
}

std::string file_text(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

fs::path write_file(const fs::path& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

namespace {
GraphOutcome run_request(const runtime::GraphRequest& request) {
    GraphOutcome outcome;
    try {
        runtime::Plan plan = runtime::prepare_graph(request, built_plugins());
        outcome.valid = true;
        if (!request.options.dry_run) outcome.result = runtime::execute(plan);
    } catch (const runtime::GraphError& e) {
        outcome.diagnostics = e.diagnostics();
    } catch (const std::exception& e) {
        outcome.error = e.what();
    }
    return outcome;
}
} // namespace

GraphOutcome run_graph_request(const runtime::GraphRequest& request) {
    return run_request(request);
}

GraphOutcome run_graph(const std::string& toml, const std::vector<std::string>& overrides,
                       std::size_t chunk_size, bool dry_run, const fs::path& folder) {
    const fs::path dir = folder.empty() ? temp_folder() : folder;
    runtime::GraphRequest request;
    request.graph = write_file(dir / "graph.toml", toml);
    request.options.overrides = overrides;
    if (chunk_size) request.options.chunk_size = chunk_size;
    request.options.output_dir = dir;
    request.options.dry_run = dry_run;
    return run_request(request);
}

GraphOutcome run_graph_file(const fs::path& graph, const fs::path& out,
                            const std::vector<std::string>& overrides, std::size_t chunk_size) {
    runtime::GraphRequest request;
    request.graph = graph;
    request.options.overrides = overrides;
    if (chunk_size) request.options.chunk_size = chunk_size;
    request.options.output_dir = out;
    return run_request(request);
}

runtime::Diagnostics graph_errors(const std::string& toml,
                                  const std::vector<std::string>& overrides) {
    return run_graph(toml, overrides, 0, true).diagnostics;
}

double figure(const runtime::RunResult& r, const std::string& block, const std::string& name) {
    for (const auto& report : r.reports)
        if (report.block == block)
            for (const auto& f : report.figures)
                if (f.name == name) return f.value;
    return std::nan("");
}

std::vector<std::vector<double>> read_csv_numbers(const fs::path& file) {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line); // header
    std::vector<std::vector<double>> rows;
    while (std::getline(in, line)) {
        std::vector<double> row;
        std::stringstream s(line);
        std::string cell;
        while (std::getline(s, cell, ',')) row.push_back(std::stod(cell));
        rows.push_back(std::move(row));
    }
    return rows;
}

} // namespace sensorflow::testing
