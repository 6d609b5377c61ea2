// The `sensorflow` command. Exit codes: 0 success; 1 the run failed (bad data, numerical
// failure, I/O); 2 command-line usage error; 3 the graph is invalid (nothing ran);
// 130 interrupted.
#include "analysis_commands.hpp"
#include "batch_command.hpp"
#include "interrupt_watchdog.hpp"
#include "runtime/executor.hpp"
#ifdef SENSORFLOW_WITH_MPI
#include "runtime/batch_mpi.hpp"
#endif
#include "runtime/nearest_name.hpp"
#include "runtime/plan_text.hpp"
#include "runtime/session.hpp"

#include <sensorflow/version.hpp>

#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>

namespace rt = sensorflow::runtime;
namespace fs = std::filesystem;

namespace {

enum ExitCode { ok = 0, run_failed = 1, usage_error = 2, invalid_graph = 3, interrupted = 130 };

std::atomic<bool> stop_requested{false};

struct CommonOptions {
    std::vector<std::string> plugin_paths;
    std::vector<std::string> overrides;
    std::vector<std::string> includes;
    std::optional<std::size_t> chunk_size;
    std::string output_dir = ".";
    std::string graph;
    bool strict = false;
    bool outputs_anywhere = false;
    bool no_fuse = false;
};

void add_graph_options(CLI::App& cmd, CommonOptions& o) {
    cmd.add_option("graph", o.graph, "Graph file (TOML)")->required();
    cmd.add_option("--set,-s", o.overrides, "Override a parameter: block.param=value (repeatable)");
    cmd.add_option(
        "--include,-i", o.includes,
        "Merge a parameter file of [blocks.NAME] tables, e.g. a calibration (repeatable)");
    cmd.add_option("--chunk-size", o.chunk_size, "Samples per processing chunk (default 4096)");
    cmd.add_option("--out,-o", o.output_dir, "Folder that relative output paths are written to");
    cmd.add_flag("--strict", o.strict,
                 "Make any missing (NaN) sample in any stream an error (as graph.strict_missing)");
    cmd.add_flag("--allow-outside-out", o.outputs_anywhere,
                 "Let output paths be absolute or leave --out through '..' (off: a graph file "
                 "cannot replace files elsewhere)");
    cmd.add_flag("--no-fuse", o.no_fuse,
                 "Run chains of sample-by-sample blocks block by block instead of as one fused "
                 "pass (the results are the same, bit for bit)");
}

std::vector<fs::path> to_paths(const std::vector<std::string>& v) {
    return {v.begin(), v.end()};
}

bool no_graph_plugins = false; // --no-graph-plugins

rt::GraphRequest request_from(const CommonOptions& o, bool dry_run) {
    rt::GraphRequest r;
    r.graph_plugins = !no_graph_plugins;
    r.graph = o.graph;
    r.includes = to_paths(o.includes);
    r.options.overrides = o.overrides;
    r.options.chunk_size = o.chunk_size;
    r.options.output_dir = o.output_dir;
    r.options.dry_run = dry_run;
    r.options.stop_check = [] { return stop_requested.load(); };
    r.options.strict_missing = o.strict;
    r.options.outputs_anywhere = o.outputs_anywhere;
    r.options.fuse = !o.no_fuse;
    return r;
}

// Missing data goes to stderr with the other diagnostics, even with --quiet: it is never silent.
// So do the runtime's notes (a branch spilled to disk).
void print_missing_data(const rt::RunResult& result) {
    for (const std::string& note : result.notes) std::cerr << "note: " << note << "\n";
    for (const std::string& line : rt::missing_data_text(result.missing)) std::cerr << line << "\n";
}

void print_reports(const rt::RunResult& result, std::ostream& out) {
    for (const rt::BlockReport& r : result.reports) {
        for (const std::string& line : r.lines) out << line << "\n";
        for (const sensorflow::Figure& f : r.figures)
            out << r.block << "." << f.name << " = " << sensorflow::detail::format_real(f.value)
                << (f.unit.empty() ? "" : " " + f.unit) << "\n";
    }
}

void print_latency(const rt::RunResult& result, std::ostream& out) {
    char line[200];
    out << "latency from a source's hand-over to the end of each block (us):\n";
    for (const rt::LatencyReport& l : result.latency) {
        std::snprintf(line, sizeof line, "  %-28s calls %10llu  p50 %9.1f  p99 %9.1f  max %9.1f\n",
                      l.block.c_str(), static_cast<unsigned long long>(l.calls), l.p50_us, l.p99_us,
                      l.max_us);
        out << line;
    }
}

// A block that writes its samples to standard output (stdout_sink) keeps it for them.
bool writes_standard_output(const rt::Plan& plan) {
    for (const rt::PlannedBlock& b : plan.blocks)
        if (b.spec().writes_stdout) return true;
    return false;
}

} // namespace

namespace {
int run_command(int argc, char** argv);
int report_failure();
} // namespace

int main(int argc, char** argv) {
#ifdef SENSORFLOW_WITH_MPI
    // Under mpirun/srun, MPI is set up before anything else (it may edit argv).
    sensorflow::runtime::mpi::started_under_mpi(argc, argv);
    const int code = run_command(argc, argv);
    sensorflow::runtime::mpi::shutdown();
    return code;
#else
    return run_command(argc, argv);
#endif
}

namespace {
int run_command(int argc, char** argv) {
    CLI::App app{"sensorflow " SENSORFLOW_SDK_VERSION
                 " — dataflow graphs of plugin blocks for correcting microsensor signals"};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string(SENSORFLOW_SDK_VERSION));
    app.footer(
        "Exit codes: 0 success, 1 run failed, 2 usage error, 3 invalid graph, 130 interrupted.\n"
        "Plugins are searched in this installation's plugin folder, SENSORFLOW_PLUGIN_PATH,\n"
        "a graph's [graph] plugin_path and --plugin-path.");
    std::vector<std::string> plugin_paths;
    app.add_option("--plugin-path", plugin_paths, "Extra plugin folder or file (repeatable)");
    app.add_flag("--no-graph-plugins", no_graph_plugins,
                 "Refuse the plugin libraries a graph's plugin_path names: a graph file that "
                 "loads plugins runs their code, so use this for graphs you did not write");

    CommonOptions run_opts, validate_opts, dot_opts;
    bool dry_run = false, quiet = false;
    app.fallthrough(); // global options such as --plugin-path may follow the subcommand
    auto* run = app.add_subcommand("run", "Run a graph");
    add_graph_options(*run, run_opts);
    run->add_flag("--dry-run", dry_run, "Check and print the resolved plan; run nothing");
    run->add_flag("--quiet,-q", quiet, "Print no figures");
    bool realtime = false;
    run->add_flag("--realtime", realtime,
                  "Measure every block's latency, from a source's hand-over of a sample to the "
                  "block's end (a sink's: end to end), and print percentiles");

    auto* validate = app.add_subcommand("validate", "Check a graph and print its resolved plan");
    add_graph_options(*validate, validate_opts);

    auto* blocks = app.add_subcommand("blocks", "List every block type with its one-line doc");

    std::string describe_type;
    auto* describe =
        app.add_subcommand("describe", "Ports, parameters, units, limits of a block type");
    describe->add_option("type", describe_type, "Block type")->required();

    sensorflow::cli::BatchOptions batch_opts;
    auto* batch = sensorflow::cli::add_batch_command(app, batch_opts);

    sensorflow::cli::InspectOptions inspect_opts;
    auto* inspect = sensorflow::cli::add_inspect_command(app, inspect_opts);
    sensorflow::cli::ResponseOptions response_opts;
    auto* response = sensorflow::cli::add_response_command(app, response_opts);

    auto* plugins =
        app.add_subcommand("plugins", "Loaded plugin files and files that failed, with reasons");

    auto* dot = app.add_subcommand("dot", "Write a graph as Graphviz dot to stdout");
    add_graph_options(*dot, dot_opts);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? ok : usage_error;
    }

    sensorflow::cli::install_interrupt_handling(stop_requested);
    // A file-size limit (ulimit -f) then fails a write with EFBIG, reported like a full disk,
    // instead of killing the process with its outputs half-made.
    std::signal(SIGXFSZ, SIG_IGN);

    rt::PluginRegistry registry;
    rt::load_plugins(registry, to_paths(plugin_paths));

    try {
        if (*blocks) {
            rt::print_block_list(registry, std::cout);
            if (!registry.failed().empty())
                std::cerr << registry.failed().size()
                          << " plugin file(s) failed to load; see `sensorflow plugins`\n";
            return ok;
        }
        if (*describe) {
            const rt::RegisteredBlock* b = registry.find(describe_type);
            if (!b) {
                std::cerr << "error: unknown block type '" << describe_type << "'";
                const std::string hint = rt::suggestion(describe_type, registry.block_types());
                if (!hint.empty()) std::cerr << " (" << hint << ")";
                std::cerr << "\n";
                return usage_error;
            }
            rt::print_block_spec(*b, std::cout);
            return ok;
        }
        if (*plugins) {
            for (const rt::LoadedPlugin& p : registry.loaded()) {
                std::cout << "loaded  " << p.file.string() << "  (" << p.name << ", SDK "
                          << p.sdk_version << ", " << p.block_types.size() << " blocks:";
                for (const auto& t : p.block_types) std::cout << " " << t;
                std::cout << ")\n";
            }
            for (const rt::FailedPlugin& f : registry.failed())
                std::cout << "failed  " << f.file.string() << ": " << f.reason << "\n";
            for (const rt::TypeConflict& c : registry.conflicts())
                std::cout << "conflict  block type '" << c.type << "' in both " << c.first.string()
                          << " and " << c.second.string() << "\n";
            return registry.conflicts().empty() ? ok : invalid_graph;
        }
        if (*validate || (*run && dry_run)) {
            const CommonOptions& o = *validate ? validate_opts : run_opts;
            rt::Plan plan = rt::prepare_graph(request_from(o, true), registry);
            rt::print_plan(plan, std::cout);
            std::cout << "graph is valid\n";
            return ok;
        }
        if (*dot) {
            rt::Plan plan = rt::prepare_graph(request_from(dot_opts, true), registry);
            rt::write_dot(plan, std::cout);
            return ok;
        }
        if (*inspect) return sensorflow::cli::run_inspect_command(inspect_opts, registry);
        if (*response) return sensorflow::cli::run_response_command(response_opts, registry);
        if (*batch) {
            batch_opts.graph_plugins = !no_graph_plugins;
            return sensorflow::cli::run_batch_command(batch_opts, registry, stop_requested);
        }
        if (*run) {
            rt::Plan plan = rt::prepare_graph(request_from(run_opts, false), registry);
            rt::ExecutionHooks hooks;
            hooks.stop = &stop_requested;
            hooks.measure_latency = realtime;
            const rt::RunResult result = rt::execute(plan, hooks);
            std::ostream& report = writes_standard_output(plan) ? std::cerr : std::cout;
            if (!quiet) print_reports(result, report);
            print_missing_data(result);
            if (realtime) print_latency(result, report);
            if (result.stopped) {
                std::cerr << "interrupted: the live inputs were ended, every block finished, "
                             "and every output holds what was processed\n";
                return interrupted;
            }
            return ok;
        }
    } catch (...) {
        // An interrupted system call (opening a FIFO, reading a pipe) fails with EINTR; what
        // the user sees is the interrupt, not that failure.
        if (stop_requested.load()) {
            std::cerr << "interrupted; no partial output was kept\n";
            return interrupted;
        }
        return report_failure();
    }
    return ok;
}

// The message and exit code of the exception being handled.
int report_failure() {
    try {
        throw;
    } catch (const rt::GraphError& e) {
        std::cerr << e.what();
        std::cerr << e.diagnostics().size() << " error(s); nothing was run\n";
        return invalid_graph;
    } catch (const rt::BatchUsageError& e) {
        std::cerr << "error: " << rt::printable(e.what()) << "\n";
        return usage_error;
    } catch (const rt::Interrupted&) {
        std::cerr << "interrupted; no partial output was kept\n";
        return interrupted;
    } catch (const std::exception& e) {
        std::cerr << "error: " << rt::printable(e.what())
                  << "\nthe run failed; no partial output was kept\n";
        return run_failed;
    } catch (...) {
        std::cerr << "error: unknown failure\nthe run failed; no partial output was kept\n";
        return run_failed;
    }
}
} // namespace
