#include "batch_command.hpp"

#include "runtime/batch.hpp"
#ifdef SENSORFLOW_WITH_MPI
#include "runtime/batch_mpi.hpp"
#endif

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <glob.h>
#include <iostream>
#include <mutex>
#include <thread>
#include <unistd.h>

namespace sensorflow::cli {

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> expand_inputs(const BatchOptions& o) {
    std::vector<fs::path> inputs;
    for (const std::string& pattern : o.input_globs) {
        glob_t matches{};
        const int rc = ::glob(pattern.c_str(), 0, nullptr, &matches);
        if (rc == GLOB_NOMATCH) {
            globfree(&matches);
            throw runtime::BatchUsageError("--inputs '" + pattern + "' matches no file");
        }
        for (std::size_t i = 0; i < matches.gl_pathc; ++i) inputs.emplace_back(matches.gl_pathv[i]);
        globfree(&matches);
    }
    if (!o.input_list.empty()) {
        std::ifstream list(o.input_list);
        if (!list)
            throw runtime::BatchUsageError("cannot read the input list '" + o.input_list + "'");
        const fs::path base = fs::path(o.input_list).parent_path();
        std::string line;
        while (std::getline(list, line)) {
            while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
            if (line.empty() || line[0] == '#') continue;
            fs::path p = line;
            inputs.push_back(p.is_absolute() ? p : base / p);
        }
    }
    return inputs;
}

// Without --bind: the graph's one parameter that names an input file (set in the graph, or
// required: an optional one left unset reads nothing and is no candidate).
std::string default_bind(const fs::path& graph, const runtime::PluginRegistry& registry) {
    runtime::Diagnostics ignored;
    const runtime::GraphDocument doc = runtime::load_graph_document(graph, ignored);
    std::vector<std::string> candidates;
    for (const runtime::BlockEntry& b : doc.blocks)
        if (const runtime::RegisteredBlock* reg = registry.find(b.type))
            for (const ParamSpec& p : reg->spec.params) {
                const bool set = std::any_of(b.params.begin(), b.params.end(),
                                             [&](const auto& e) { return e.name == p.name; });
                if (p.type == ParamType::input_path && (set || p.required))
                    candidates.push_back(b.name + "." + p.name);
            }
    if (candidates.size() == 1) return candidates.front();
    std::string list;
    for (const auto& c : candidates) list += " " + c;
    throw runtime::BatchUsageError(
        "say which parameter receives each input with --bind block.param" +
        (candidates.empty() ? std::string(" (the graph has no input-file parameter)")
                            : " (candidates:" + list + ")"));
}

std::string duration_text(double s) {
    char buf[32];
    if (s < 60)
        std::snprintf(buf, sizeof buf, "%.0fs", s);
    else if (s < 3600)
        std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60,
                      static_cast<int>(s) % 60);
    else
        std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s) / 3600,
                      static_cast<int>(s) % 3600 / 60);
    return buf;
}

// Reports progress on stderr until told to stop: a redrawn bar on a terminal, a line every few
// seconds otherwise (logs, CI).
class ProgressReporter {
public:
    ProgressReporter(const runtime::BatchProgress& progress, bool enabled)
        : progress_(progress)
        , terminal_(::isatty(STDERR_FILENO) != 0) {
        if (enabled) thread_ = std::thread([this] { loop(); });
    }
    ~ProgressReporter() { stop(); }
    void stop() {
        {
            std::lock_guard lock(mutex_);
            done_ = true;
        }
        wake_.notify_all();
        if (thread_.joinable()) thread_.join();
    }

private:
    void loop() {
        const auto start = std::chrono::steady_clock::now();
        const auto period =
            terminal_ ? std::chrono::milliseconds(250) : std::chrono::milliseconds(5000);
        std::unique_lock lock(mutex_);
        while (!wake_.wait_for(lock, period, [this] { return done_; })) print(start, false);
        print(start, true);
    }
    void print(std::chrono::steady_clock::time_point start, bool last) {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const std::size_t done = progress_.finished.load(), total = progress_.total;
        const double samples = static_cast<double>(progress_.samples.load());
        const double fraction =
            total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
        char text[256];
        const std::string eta =
            done > 0 && done < total ? duration_text(elapsed / fraction - elapsed) : "-";
        std::snprintf(text, sizeof text,
                      "%zu/%zu runs  %.2f M samples  %.2f M samples/s  elapsed %s  eta %s", done,
                      total, samples / 1e6, elapsed > 0 ? samples / elapsed / 1e6 : 0.0,
                      duration_text(elapsed).c_str(), eta.c_str());
        if (terminal_) {
            const int width = 30;
            const int filled = static_cast<int>(fraction * width);
            std::fprintf(stderr, "\r[%s%s] %s",
                         std::string(static_cast<std::size_t>(filled), '#').c_str(),
                         std::string(static_cast<std::size_t>(width - filled), ' ').c_str(), text);
            if (last) std::fprintf(stderr, "\n");
        } else if (!last || done > 0) {
            std::fprintf(stderr, "progress: %s\n", text);
        }
        std::fflush(stderr);
    }

    const runtime::BatchProgress& progress_;
    bool terminal_;
    std::thread thread_;
    std::mutex mutex_;
    std::condition_variable wake_;
    bool done_ = false;
};

} // namespace

CLI::App* add_batch_command(CLI::App& app, BatchOptions& o) {
    auto* cmd = app.add_subcommand("batch",
                                   "Run a graph over many inputs and parameter grids, in parallel");
    cmd->add_option("graph", o.graph, "Graph file (TOML)")->required();
    cmd->add_option("--inputs", o.input_globs,
                    "Input files, as a quoted glob such as 'data/*.csv' (repeatable)");
    cmd->add_option("--input-list", o.input_list, "A file listing input files, one per line");
    cmd->add_option("--bind", o.bind,
                    "Parameter that receives each input's path (default: the graph's only "
                    "input-file parameter)");
    cmd->add_option("--sweep", o.sweeps,
                    "A grid axis: block.param=v1,v2,... (repeatable; axes are crossed)");
    cmd->add_option("--set,-s", o.overrides,
                    "Override a parameter in every run: block.param=value");
    cmd->add_option("--include,-i", o.includes, "Merge a parameter file into every run");
    cmd->add_option("--chunk-size", o.chunk_size, "Samples per processing chunk");
    cmd->add_option("--out,-o", o.output_dir,
                    "Output folder: one subfolder per run, and summary.csv/.json");
    cmd->add_option("-j,--jobs", o.threads, "Runs at once (default: the number of cores)");
    cmd->add_flag("--resume", o.resume,
                  "Skip runs whose outputs are complete and whose provenance matches");
    cmd->add_flag("--quiet,-q", o.quiet, "No progress and no table");
    cmd->add_flag("--strict", o.strict,
                  "Make any missing (NaN) sample an error in every run (as graph.strict_missing)");
    cmd->add_flag("--allow-outside-out", o.outputs_anywhere,
                  "Let output paths be absolute or leave each run's folder through '..'");
    return cmd;
}

int run_batch_command(const BatchOptions& o, runtime::PluginRegistry& registry,
                      const std::atomic<bool>& stop) {
    runtime::BatchRequest request;
    request.graph = o.graph;
    // Once, before any thread starts.
    runtime::load_graph_plugins(request.graph, registry, o.graph_plugins);
    request.includes = {o.includes.begin(), o.includes.end()};
    request.overrides = o.overrides;
    request.inputs = expand_inputs(o);
    if (!request.inputs.empty())
        request.bind = o.bind.empty() ? default_bind(request.graph, registry) : o.bind;
    for (const std::string& s : o.sweeps) request.sweeps.push_back(runtime::parse_sweep(s));
    request.output_dir = o.output_dir;
    request.chunk_size = o.chunk_size;
    request.threads = o.threads ? o.threads : std::max(1u, std::thread::hardware_concurrency());
    request.resume = o.resume;
    request.strict_missing = o.strict;
    request.outputs_anywhere = o.outputs_anywhere;

    const auto items = runtime::plan_batch(request); // the same on every rank
    runtime::check_batch(request, items, registry);
    fs::create_directories(request.output_dir);
    runtime::BatchProgress progress;
    progress.total = items.size();
    std::vector<runtime::ItemResult> results;
#ifdef SENSORFLOW_WITH_MPI
    if (runtime::mpi::size() > 1) {
        const bool coordinator = runtime::mpi::rank() == 0;
        {
            ProgressReporter reporter(progress, coordinator && !o.quiet);
            results =
                runtime::mpi::run_batch_distributed(request, items, registry, &stop, progress);
        }
        if (!coordinator) return 0; // rank 0 reports for everyone
    } else
#endif
    {
        ProgressReporter reporter(progress, !o.quiet);
        results = runtime::run_batch(request, items, registry, &stop, progress);
    }
    runtime::write_summary(request, items, results);
    if (!o.quiet) std::cout << runtime::summary_table(items, results);
    std::cout << "summary: " << (request.output_dir / "summary.csv").string() << "\n";
    if (stop.load()) {
        std::cerr << "interrupted; the runs not completed are marked in the summary (--resume "
                     "redoes them)\n";
        return 130;
    }
    for (const auto& r : results)
        if (r.status != runtime::ItemStatus::done && r.status != runtime::ItemStatus::skipped)
            return 1;
    return 0;
}

} // namespace sensorflow::cli
