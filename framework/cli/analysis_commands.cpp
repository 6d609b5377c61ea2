#include "analysis_commands.hpp"

#include "runtime/executor.hpp"
#include "runtime/nearest_name.hpp"
#include "runtime/session.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>

namespace sensorflow::cli {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> header_of(const std::string& file) {
    std::ifstream in(file);
    if (!in) throw Error("cannot read '" + file + "'");
    std::string line;
    while (std::getline(in, line) && (line.empty() || line[0] == '#')) {
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> names;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = line.find(',', start);
        std::string name = line.substr(start, comma == std::string::npos ? comma : comma - start);
        while (!name.empty() && name.front() == ' ') name.erase(name.begin());
        while (!name.empty() && name.back() == ' ') name.pop_back();
        names.push_back(name);
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return names;
}

} // namespace

CLI::App* add_inspect_command(CLI::App& app, InspectOptions& o) {
    auto* cmd =
        app.add_subcommand("inspect", "How a CSV recording was sampled: rate, jitter, gaps");
    cmd->add_option("file", o.file, "CSV file with a time column")->required();
    cmd->add_option("--time-column", o.time_column,
                    "Column holding the time (default: time_s, else the first)");
    cmd->add_option("--time-unit", o.time_unit, "Unit of the time column: s, ms, us or ns");
    cmd->add_option("--gap-factor", o.gap_factor,
                    "A step longer than this many median steps is a gap");
    return cmd;
}

int run_inspect_command(const InspectOptions& o, const runtime::PluginRegistry& registry) {
    const std::vector<std::string> header = header_of(o.file);
    std::string time = o.time_column;
    if (time.empty())
        time = std::find(header.begin(), header.end(), "time_s") != header.end() ? "time_s"
                                                                                 : header[0];
    if (std::find(header.begin(), header.end(), time) == header.end())
        throw Error("no column '" + time + "' in " + o.file + " (" +
                    runtime::suggestion(time, header) + ")");
    std::string value;
    for (const std::string& h : header)
        if (h != time) {
            value = h;
            break;
        }
    if (value.empty())
        throw Error(o.file + " has no column besides the time column '" + time + "'");
    // The same graph a user would write: csv_source -> sampling_report.
    const std::string text =
        "[graph]\nconnections = [\"src." + value +
        " -> report.in\"]\n"
        "[blocks.src]\ntype = \"csv_source\"\npath = " +
        detail::quote_toml(fs::absolute(o.file).string()) + "\ncolumns = [" +
        detail::quote_toml(value) + "]\ntime_column = " + detail::quote_toml(time) +
        "\ntime_unit = " + detail::quote_toml(o.time_unit) +
        "\nbad_time = \"drop\"\n[blocks.report]\ntype = \"sampling_report\"\ngap_factor = " +
        detail::format_real(o.gap_factor) + "\n";
    runtime::Diagnostics problems;
    runtime::GraphDocument doc =
        runtime::parse_graph_document(text, "sensorflow inspect", problems);
    if (!problems.empty()) throw runtime::GraphError(std::move(problems));
    runtime::PlanOptions options;
    runtime::Plan plan = runtime::build_plan(std::move(doc), registry, options);
    const runtime::RunResult result = runtime::execute(plan);
    std::cout << o.file << "\n";
    for (const auto& r : result.reports) {
        for (const auto& line : r.lines) std::cout << "  " << line << "\n";
        for (const auto& f : r.figures)
            std::cout << "  " << f.name << " = " << detail::format_real(f.value)
                      << (f.unit.empty() ? "" : " " + f.unit) << "\n";
    }
    return 0;
}

CLI::App* add_response_command(CLI::App& app, ResponseOptions& o) {
    auto* cmd =
        app.add_subcommand("response", "A block's frequency response as CSV, without running data");
    cmd->add_option("graph", o.graph, "Graph file holding the block")->required();
    cmd->add_option("block", o.block, "Instance name of a linear time-invariant block")->required();
    cmd->add_option("--set,-s", o.overrides, "Override a parameter: block.param=value");
    cmd->add_option("--freqs", o.frequencies, "Frequencies in Hz (comma-separated)")
        ->delimiter(',');
    cmd->add_option("--from", o.from_hz, "Lowest frequency of a log-spaced sweep (Hz)");
    cmd->add_option("--to", o.to_hz, "Highest frequency of the sweep (Hz; default: Nyquist)");
    cmd->add_option("--points", o.points, "Points of the sweep (default 50)");
    return cmd;
}

int run_response_command(const ResponseOptions& o, runtime::PluginRegistry& registry) {
    runtime::GraphRequest request;
    request.graph = o.graph;
    request.options.overrides = o.overrides;
    request.options.dry_run = true;
    runtime::Plan plan = runtime::prepare_graph(request, registry);
    const runtime::PlannedBlock* found = nullptr;
    std::vector<std::string> names;
    for (const auto& b : plan.blocks) {
        // A block applied per channel is its instances, alike but for the channel: the first.
        const bool first_instance = b.lanes > 1 && b.lane == 0 && b.name.starts_with(o.block + "[");
        if (b.lane == 0)
            names.push_back(b.lanes > 1 ? b.name.substr(0, b.name.rfind('[')) : b.name);
        if (b.name == o.block || first_instance) found = &b;
    }
    if (!found)
        throw Error("no block named '" + o.block + "' in " + o.graph + " (" +
                    runtime::suggestion(o.block, names) + ")");
    if (!found->block->has_frequency_response())
        throw Error("block '" + o.block + "' (" + found->spec().type +
                    ") has no frequency response (it is not a linear time-invariant filter)");
    const double rate = found->inputs.empty() ? found->outputs.front().sample_rate_hz
                                              : found->inputs.front().sample_rate_hz;
    std::vector<double> freqs = o.frequencies;
    if (freqs.empty()) {
        const double hi = o.to_hz.value_or(rate / 2), lo = o.from_hz.value_or(hi / 1000);
        if (!(lo > 0 && hi > lo)) throw Error("--from and --to must satisfy 0 < from < to");
        const unsigned n = std::max(2u, o.points);
        for (unsigned i = 0; i < n; ++i)
            freqs.push_back(lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)));
    }
    std::cout << "frequency_hz,magnitude,magnitude_db,phase_rad,phase_deg\n";
    for (double f : freqs) {
        const std::complex<double> h = found->block->frequency_response(f);
        const double mag = std::abs(h), phase = std::arg(h);
        std::cout << detail::format_real(f) << "," << detail::format_real(mag) << ","
                  << detail::format_real(20 * std::log10(mag)) << "," << detail::format_real(phase)
                  << "," << detail::format_real(phase * 180 / std::numbers::pi) << "\n";
    }
    return 0;
}

} // namespace sensorflow::cli
