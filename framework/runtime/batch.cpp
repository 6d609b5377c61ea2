#include "runtime/batch.hpp"

#include "runtime/output_commit.hpp"

#include <sensorflow/json.hpp>
#include <sensorflow/output_file.hpp>
#include <sensorflow/version.hpp>

#include <toml++/toml.h>

#include <chrono>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

namespace sensorflow::runtime {

namespace fs = std::filesystem;

namespace {

constexpr const char* provenance_file = ".sensorflow-run.toml";

std::string file_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// A folder name from a grid point: "lp.cutoff_hz=2,ekf.r=0.001" -> "lp.cutoff_hz=2_ekf.r=0.001".
std::string folder_name(std::string text) {
    for (char& c : text)
        if (c == '/' || c == '\\' || c == ' ' || c == '"' || c == '\'' || c == '[' || c == ']' ||
            c == ',')
            c = '_';
    return text;
}

std::string csv_field(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

std::string number(double v) {
    if (!std::isfinite(v)) return "null";
    return detail::format_real(v);
}

bool read_provenance(const fs::path& file, const std::string& key, ItemResult& result) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) return false;
    try {
        const toml::table t = toml::parse_file(file.string());
        if (t["key"].value_or(std::string()) != key) return false;
        result.samples = static_cast<std::uint64_t>(t["samples"].value_or(std::int64_t{0}));
        result.seconds = t["seconds"].value_or(0.0);
        if (const toml::table* figures = t["figures"].as_table())
            for (auto&& [name, value] : *figures)
                result.figures.emplace_back(std::string(name.str()), value.value_or(std::nan("")));
        return true;
    } catch (const std::exception&) {
        return false; // unreadable: redo the item
    }
}

void write_provenance(const fs::path& file, const std::string& key, const ItemResult& result,
                      const std::string& provenance) {
    OutputFile out(file);
    out.write("# written last by `sensorflow batch`: this run's outputs are complete\n");
    out.write("key = " + detail::quote_toml(key) + "\nsamples = " + std::to_string(result.samples) +
              "\nseconds = " + detail::format_real(result.seconds) +
              "\nprovenance = " + detail::quote_toml(provenance) + "\n[figures]\n");
    for (const auto& [name, value] : result.figures)
        out.write(detail::quote_toml(name) + " = " +
                  (std::isfinite(value) ? detail::format_real(value) : "nan") + "\n");
    OutputFile* marker = &out;
    publish_outputs(std::span<OutputFile* const>(&marker, 1));
}

} // namespace

const char* outcome_name(ItemStatus status) {
    return status == ItemStatus::skipped ? status_name(ItemStatus::done) : status_name(status);
}

const char* status_name(ItemStatus status) {
    switch (status) {
    case ItemStatus::done:
        return "ok";
    case ItemStatus::failed:
        return "failed";
    case ItemStatus::skipped:
        return "resumed";
    case ItemStatus::interrupted:
        return "interrupted";
    }
    return "?";
}

Sweep parse_sweep(const std::string& text) {
    const std::size_t eq = text.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
        throw BatchUsageError("--sweep '" + text + "': write block.param=v1,v2,...");
    Sweep sweep{text.substr(0, eq), {}};
    if (sweep.parameter.find('.') == std::string::npos)
        throw BatchUsageError("--sweep '" + text + "': the parameter must be block.param");
    int depth = 0;
    bool quoted = false;
    std::string current;
    for (char c : text.substr(eq + 1)) {
        if (c == '"') quoted = !quoted;
        if (!quoted && (c == '[' || c == '{')) ++depth; // arrays and inline tables hold commas
        if (!quoted && (c == ']' || c == '}')) --depth;
        if (c == ',' && depth == 0 && !quoted) {
            sweep.values.push_back(current);
            current.clear();
            continue;
        }
        current += c;
    }
    sweep.values.push_back(current);
    for (const auto& v : sweep.values)
        if (v.empty()) throw BatchUsageError("--sweep '" + text + "': empty value");
    return sweep;
}

std::vector<WorkItem> plan_batch(const BatchRequest& request) {
    // The grid: every combination of sweep values, the first sweep varying slowest.
    std::vector<std::vector<std::pair<std::string, std::string>>> grid{{}};
    for (const Sweep& sweep : request.sweeps) {
        std::vector<std::vector<std::pair<std::string, std::string>>> next;
        for (const auto& point : grid)
            for (const std::string& v : sweep.values) {
                auto p = point;
                p.emplace_back(sweep.parameter, v);
                next.push_back(std::move(p));
            }
        grid = std::move(next);
    }
    std::vector<fs::path> inputs = request.inputs;
    if (inputs.empty()) inputs.emplace_back();
    std::vector<WorkItem> items;
    for (const fs::path& input : inputs) {
        for (const auto& point : grid) {
            WorkItem item;
            item.index = items.size();
            item.input = input;
            item.sweep_values = point;
            std::string grid_label;
            for (const auto& [param, value] : point)
                grid_label += (grid_label.empty() ? "" : ",") + param + "=" + value;
            fs::path dir = request.output_dir;
            if (!input.empty()) dir /= input.stem();
            if (!grid_label.empty()) dir /= folder_name(grid_label);
            if (input.empty() && grid_label.empty()) dir /= "run";
            item.output_dir = dir;
            item.label = input.empty() ? grid_label
                                       : input.filename().string() +
                                             (grid_label.empty() ? "" : " " + grid_label);
            if (item.label.empty()) item.label = "run";
            items.push_back(std::move(item));
        }
    }
    // Two inputs with one stem would write into one folder: keep them apart.
    for (std::size_t i = 0; i < items.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
            if (items[j].output_dir == items[i].output_dir)
                throw Error("inputs '" + items[j].input.string() + "' and '" +
                            items[i].input.string() + "' would write into one folder '" +
                            items[i].output_dir.string() +
                            "': give inputs with distinct file names");
    return items;
}

std::string provenance_key(const BatchRequest& request, const WorkItem& item) {
    std::string text =
        std::string("sensorflow ") + sdk_version + "\ngraph " + fnv1a_hex(file_text(request.graph));
    for (const auto& inc : request.includes) text += "\ninclude " + fnv1a_hex(file_text(inc));
    for (const auto& o : request.overrides) text += "\nset " + o;
    for (const auto& [p, v] : item.sweep_values) text += "\nsweep " + p + "=" + v;
    if (request.chunk_size) text += "\nchunk " + std::to_string(*request.chunk_size);
    if (request.strict_missing) text += "\nstrict";
    if (!item.input.empty()) {
        std::error_code ec;
        const auto size = fs::file_size(item.input, ec);
        const auto mtime = fs::last_write_time(item.input, ec).time_since_epoch().count();
        text += "\ninput " + fs::absolute(item.input).string() + " " + std::to_string(size) + " " +
                std::to_string(mtime) + "\nbind " + request.bind;
    }
    return fnv1a_hex(text);
}

namespace {

GraphRequest item_graph(const BatchRequest& request, const WorkItem& item) {
    GraphRequest graph;
    graph.graph = request.graph;
    graph.includes = request.includes;
    graph.options.overrides = request.overrides;
    if (!item.input.empty())
        graph.options.overrides.push_back(request.bind + "=" + fs::absolute(item.input).string());
    for (const auto& [p, v] : item.sweep_values) graph.options.overrides.push_back(p + "=" + v);
    graph.options.chunk_size = request.chunk_size;
    graph.options.strict_missing = request.strict_missing;
    graph.options.outputs_anywhere = request.outputs_anywhere;
    graph.options.output_dir = item.output_dir;
    return graph;
}

} // namespace

void check_batch(const BatchRequest& request, const std::vector<WorkItem>& items,
                 const PluginRegistry& registry) {
    // Every grid point with the first input: a misspelt sweep parameter or a value the block
    // refuses fails here, at once, instead of in every run. Only the sweep is judged: when the
    // graph is invalid without it too (a bad first input), the runs report that one by one.
    if (request.sweeps.empty() || items.empty()) return;
    auto valid = [&](const WorkItem& item, std::string* error) {
        GraphRequest graph = item_graph(request, item);
        graph.options.dry_run = true;
        try {
            prepare_graph_readonly(graph, registry);
            return true;
        } catch (const GraphError& e) {
            if (error) *error = e.what();
            return false;
        }
    };
    WorkItem base = items.front();
    base.sweep_values.clear();
    if (!valid(base, nullptr)) return;
    for (const WorkItem& item : items) {
        if (item.input != items.front().input) continue;
        std::string error;
        if (valid(item, &error)) continue;
        std::string point;
        for (const auto& [p, v] : item.sweep_values)
            point += (point.empty() ? "" : ", ") + p + "=" + v;
        while (!error.empty() && error.back() == '\n') error.pop_back();
        for (char& c : error)
            if (c == '\n') c = ' '; // one line: usage errors are printed with escapes
        throw BatchUsageError("the sweep makes the graph invalid at " + point +
                              "; no run was started: " + error);
    }
}

ItemResult run_item(const BatchRequest& request, const WorkItem& item,
                    const PluginRegistry& registry, const std::atomic<bool>* stop,
                    const std::function<void(std::uint64_t)>& on_samples) {
    ItemResult result;
    const fs::path marker = item.output_dir / provenance_file;
    const std::string key = provenance_key(request, item);
    if (request.resume && read_provenance(marker, key, result)) {
        result.status = ItemStatus::skipped;
        if (on_samples) on_samples(result.samples);
        return result;
    }
    std::error_code ec;
    fs::remove(marker, ec); // incomplete until written again at the end

    const GraphRequest graph = item_graph(request, item);

    const auto start = std::chrono::steady_clock::now();
    std::uint64_t reported = 0;
    try {
        Plan plan = prepare_graph_readonly(graph, registry);
        ExecutionHooks hooks;
        hooks.stop = stop;
        hooks.progress = [&](std::uint64_t done, std::optional<std::uint64_t>) {
            if (on_samples && done > reported) on_samples(done - reported);
            reported = done;
        };
        const RunResult run = execute(plan, hooks);
        if (on_samples && run.source_samples > reported) on_samples(run.source_samples - reported);
        result.samples = run.source_samples;
        for (const BlockReport& r : run.reports)
            for (const Figure& f : r.figures)
                result.figures.emplace_back(r.block + "." + f.name, f.value);
        result.status = ItemStatus::done;
        result.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        fs::create_directories(item.output_dir, ec);
        write_provenance(marker, key, result, plan.provenance);
    } catch (const Interrupted&) {
        result.status = ItemStatus::interrupted;
        result.error = "interrupted";
    } catch (const GraphError& e) {
        result.status = ItemStatus::failed;
        result.error = e.what();
        while (!result.error.empty() && result.error.back() == '\n') result.error.pop_back();
    } catch (const std::exception& e) {
        result.status = ItemStatus::failed;
        result.error = e.what();
    }
    if (result.status != ItemStatus::done)
        result.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

std::vector<ItemResult> run_batch(const BatchRequest& request, const std::vector<WorkItem>& items,
                                  const PluginRegistry& registry, const std::atomic<bool>* stop,
                                  BatchProgress& progress) {
    std::vector<ItemResult> results(items.size());
    progress.total = items.size();
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
        while (true) {
            const std::size_t i = next.fetch_add(1);
            if (i >= items.size()) return;
            if (stop && stop->load()) {
                results[i].status = ItemStatus::interrupted;
                results[i].error = "not started: interrupted";
            } else {
                results[i] = run_item(request, items[i], registry, stop,
                                      [&](std::uint64_t n) { progress.samples += n; });
            }
            ++progress.finished;
        }
    };
    const unsigned threads =
        std::max(1u, std::min<unsigned>(request.threads, static_cast<unsigned>(items.size())));
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    return results;
}

void write_summary(const BatchRequest& request, const std::vector<WorkItem>& items,
                   const std::vector<ItemResult>& results) {
    // Columns: fixed ones, each swept parameter, then every figure any run reported, by name:
    // a resumed run's figures come back from its provenance file in another order, and the
    // columns must not move with --resume.
    std::vector<std::string> sweep_columns;
    for (const Sweep& s : request.sweeps) sweep_columns.push_back(s.parameter);
    std::vector<std::string> figure_columns;
    for (const ItemResult& r : results)
        for (const auto& [name, _] : r.figures) figure_columns.push_back(name);
    std::sort(figure_columns.begin(), figure_columns.end());
    figure_columns.erase(std::unique(figure_columns.begin(), figure_columns.end()),
                         figure_columns.end());

    OutputFile csv(request.output_dir / "summary.csv");
    OutputFile json(request.output_dir / "summary.json");
    std::string header = "input";
    for (const auto& c : sweep_columns) header += "," + csv_field(c);
    header += ",status,resumed,seconds,samples,output_dir";
    for (const auto& c : figure_columns) header += "," + csv_field(c);
    csv.write(header + ",error\n");
    Json runs = Json::array();
    for (std::size_t i = 0; i < items.size(); ++i) {
        const WorkItem& item = items[i];
        const ItemResult& r = results[i];
        std::string row = csv_field(item.input.string());
        Json run = {{"input", item.input.string()}};
        for (const auto& c : sweep_columns) {
            std::string v;
            for (const auto& [p, value] : item.sweep_values)
                if (p == c) v = value;
            row += "," + csv_field(v);
            run[c] = v;
        }
        const bool resumed = r.status == ItemStatus::skipped;
        row += std::string(",") + outcome_name(r.status) + "," + (resumed ? "true" : "false") +
               "," + number(r.seconds) + "," + std::to_string(r.samples) + "," +
               csv_field(item.output_dir.string());
        run["status"] = outcome_name(r.status);
        run["resumed"] = resumed;
        set_number(run, "seconds", r.seconds);
        run["samples"] = r.samples;
        run["output_dir"] = item.output_dir.string();
        Json figures = Json::object();
        for (const auto& c : figure_columns) {
            const auto found = std::find_if(r.figures.begin(), r.figures.end(),
                                            [&](const auto& f) { return f.first == c; });
            const double v = found == r.figures.end() ? std::nan("") : found->second;
            row += "," + (std::isfinite(v) ? detail::format_real(v) : std::string());
            if (found != r.figures.end()) set_number(figures, c, v);
        }
        run["figures"] = std::move(figures);
        std::string one_line_error = r.error;
        for (char& c : one_line_error)
            if (c == '\n') c = ' ';
        csv.write(row + "," + csv_field(one_line_error) + "\n");
        run["error"] = r.error.empty() ? Json(nullptr) : Json(r.error);
        runs.push_back(std::move(run));
    }
    json.write(json_text(runs));
    OutputFile* both[] = {&csv, &json};
    publish_outputs(both);
}

std::string summary_table(const std::vector<WorkItem>& items,
                          const std::vector<ItemResult>& results) {
    std::size_t width = 5;
    for (const auto& item : items) width = std::max(width, item.label.size());
    std::ostringstream out;
    char line[512];
    std::snprintf(line, sizeof line, "%-*s  %-11s %9s %12s\n", static_cast<int>(width), "run",
                  "status", "seconds", "samples");
    out << line;
    std::size_t failed = 0;
    for (std::size_t i = 0; i < items.size(); ++i) {
        std::snprintf(line, sizeof line, "%-*s  %-11s %9.3f %12llu", static_cast<int>(width),
                      items[i].label.c_str(), status_name(results[i].status), results[i].seconds,
                      static_cast<unsigned long long>(results[i].samples));
        out << line;
        if (!results[i].error.empty()) {
            const std::string first_line = results[i].error.substr(0, results[i].error.find('\n'));
            out << "  " << first_line.substr(0, 160);
        }
        out << "\n";
        failed +=
            results[i].status == ItemStatus::failed || results[i].status == ItemStatus::interrupted;
    }
    out << items.size() << " runs, " << (items.size() - failed) << " complete, " << failed
        << " failed\n";
    return out.str();
}

} // namespace sensorflow::runtime
