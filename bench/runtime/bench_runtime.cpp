// sensorflow_bench_runtime: the runtime measured as ratios against hand-written loops, both sides
// timed in the same run (thread CPU time), interleaved, best of N repetitions. Absolute speeds
// depend on the machine and its load; the ratios are what the goals in bench/README.md are stated
// in.
//
// Each runtime measurement is real: the plugins are loaded from the build tree, the graph is TOML
// text written to a temporary file, prepare_graph() plans it (untimed) and execute() runs it
// (timed, including the executor's buffer set-up). Before timing, every graph is run once with
// `stats` sinks and its count, mean, min and max are checked against the reference loop's.
#include "common/bench_harness.hpp"
#include "runtime/executor.hpp"
#include "runtime/session.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <time.h>
#include <unistd.h>

namespace fs = std::filesystem;
namespace rt = sensorflow::runtime;

namespace {

using namespace sensorflow::bench;

// ---------------------------------------------------------------------------------------------
// Harness

template <class F>
double time_once(F&& f) {
    const double t0 = thread_cpu_seconds();
    f();
    return thread_cpu_seconds() - t0;
}

// ---------------------------------------------------------------------------------------------
// The hand-written reference loops (what a programmer would write without the framework)

struct ChainParams { // gain k1 -> offset c1 -> gain k2 -> offset c2 -> gain k3
    double k1 = 1.25, c1 = 0.5, k2 = 0.75, c2 = -1.0, k3 = 2.0;
};
struct SineParams {
    double rate = 1000.0, amplitude = 2.0, frequency = 1.0, phase = 0.3, offset = 0.1;
};
constexpr double constant_value = 1.5;
constexpr SineParams sine_a{}, sine_b{1000.0, 0.5, 3.0, -0.7, 0.0};

/// Buffer `i` of at least `size` doubles, kept from call to call: a hand-written program sets up
/// its buffers once, so the reference loops do not pay allocation and page faults per repetition
/// (the first repetition does; best of N drops it). The runtime's time does include execute()'s
/// own buffer set-up.
double* scratch(std::size_t i, std::size_t size) {
    static std::vector<std::vector<double>> buffers;
    if (buffers.size() <= i) buffers.resize(i + 1);
    if (buffers[i].size() < size) buffers[i].resize(size);
    return buffers[i].data();
}

inline double chain5(const ChainParams& p, double x) {
    return (((x * p.k1 + p.c1) * p.k2) + p.c2) * p.k3;
}

// scale_offset -> polynomial -> clip -> unit_convert (deg/s to rad/s) -> gain.
struct MixedParams {
    double scale = 0.9, offset = 0.1, centre = 0.3, c0 = 0.1, c1 = 1.0, c2 = -0.02;
    double lo = -5.0, hi = 5.0, to_rad = std::numbers::pi / 180.0, k = 2.0;
};

inline double mixed5(const MixedParams& p, double x) {
    const double v = p.scale * x + p.offset, t = v - p.centre;
    double y = 0.0;
    y = y * t + p.c2;
    y = y * t + p.c1;
    y = y * t + p.c0;
    y = y < p.lo ? p.lo : (y > p.hi ? p.hi : y);
    return p.k * (p.to_rad * y + 0.0);
}

/// The `constant` source into a null sink: fill a chunk-sized buffer, chunk after chunk.
template <class Sink>
void ref_fill(std::uint64_t n, std::size_t chunk, Sink& sink) {
    const double value = opaque(constant_value);
    double* xs = scratch(0, chunk);
    for (std::uint64_t done = 0; done < n;) {
        const std::size_t m = static_cast<std::size_t>(std::min<std::uint64_t>(chunk, n - done));
        for (std::size_t i = 0; i < m; ++i) xs[i] = value;
        sink(std::span<const double>(xs, m));
        done += m;
    }
}

/// A chain of blocks on the constant source fused into one pass over the source's chunk: f(p, x)
/// per sample. The source still fills its buffer (the barrier stops the compiler hoisting the
/// whole chain out of the loop, which would leave a memset), so the reference is "source + one
/// fused pass" per chunk.
template <class Params, class F, class Sink>
void ref_fused(std::uint64_t n, std::size_t chunk, F f, Sink& sink) {
    const double value = opaque(constant_value);
    const Params p = opaque(Params{});
    double* xs = scratch(0, chunk);
    double* ys = scratch(1, chunk);
    for (std::uint64_t done = 0; done < n;) {
        const std::size_t m = static_cast<std::size_t>(std::min<std::uint64_t>(chunk, n - done));
        for (std::size_t i = 0; i < m; ++i) xs[i] = value;
        escape(xs);
        for (std::size_t i = 0; i < m; ++i) ys[i] = f(p, xs[i]);
        sink(std::span<const double>(ys, m));
        done += m;
    }
}

/// The 5 trivial blocks fused.
template <class Sink>
void ref_chain(std::uint64_t n, std::size_t chunk, Sink& sink) {
    ref_fused<ChainParams>(n, chunk, chain5, sink);
}

/// The 5 mixed blocks fused.
template <class Sink>
void ref_mixed(std::uint64_t n, std::size_t chunk, Sink& sink) {
    ref_fused<MixedParams>(n, chunk, mixed5, sink);
}

/// The 5 trivial blocks as 5 separate hand-written passes, one buffer per stream, as a
/// block-at-a-time executor with no overhead at all would run them (the barriers stop the
/// compiler fusing the loops). The runtime can at best match this; the fused loop is the goal.
template <class Sink>
void ref_passes(std::uint64_t n, std::size_t chunk, Sink& sink) {
    const double value = opaque(constant_value);
    const ChainParams p = opaque(ChainParams{});
    double *b0 = scratch(0, chunk), *b1 = scratch(1, chunk), *b2 = scratch(2, chunk),
           *b3 = scratch(3, chunk), *b4 = scratch(4, chunk), *b5 = scratch(5, chunk);
    for (std::uint64_t done = 0; done < n;) {
        const std::size_t m = static_cast<std::size_t>(std::min<std::uint64_t>(chunk, n - done));
        for (std::size_t i = 0; i < m; ++i) b0[i] = value;
        escape(b0);
        for (std::size_t i = 0; i < m; ++i) b1[i] = p.k1 * b0[i];
        escape(b1);
        for (std::size_t i = 0; i < m; ++i) b2[i] = b1[i] + p.c1;
        escape(b2);
        for (std::size_t i = 0; i < m; ++i) b3[i] = p.k2 * b2[i];
        escape(b3);
        for (std::size_t i = 0; i < m; ++i) b4[i] = b3[i] + p.c2;
        escape(b4);
        for (std::size_t i = 0; i < m; ++i) b5[i] = p.k3 * b4[i];
        sink(std::span<const double>(b5, m));
        done += m;
    }
}

inline double sine_at(const SineParams& s, double omega, std::uint64_t index) {
    // As the `sine` block: offset + amplitude sin(omega t + phase), t = index / rate.
    return s.offset +
           s.amplitude * std::sin(omega * (static_cast<double>(index) / s.rate) + s.phase);
}

/// sine -> the 5 trivial blocks, fused into one loop.
template <class Sink>
void ref_sine_chain(std::uint64_t n, std::size_t chunk, Sink& sink) {
    const SineParams s = opaque(sine_a);
    const double omega = 2 * std::numbers::pi * s.frequency;
    const ChainParams p = opaque(ChainParams{});
    double* ys = scratch(0, chunk);
    for (std::uint64_t done = 0; done < n;) {
        const std::size_t m = static_cast<std::size_t>(std::min<std::uint64_t>(chunk, n - done));
        for (std::size_t i = 0; i < m; ++i) ys[i] = chain5(p, sine_at(s, omega, done + i));
        sink(std::span<const double>(ys, m));
        done += m;
    }
}

/// Two sines multiplied, fused into one loop.
template <class Sink>
void ref_sine_product(std::uint64_t n, std::size_t chunk, Sink& sink) {
    const SineParams a = opaque(sine_a), b = opaque(sine_b);
    const double wa = 2 * std::numbers::pi * a.frequency, wb = 2 * std::numbers::pi * b.frequency;
    double* ys = scratch(0, chunk);
    for (std::uint64_t done = 0; done < n;) {
        const std::size_t m = static_cast<std::size_t>(std::min<std::uint64_t>(chunk, n - done));
        for (std::size_t i = 0; i < m; ++i)
            ys[i] = sine_at(a, wa, done + i) * sine_at(b, wb, done + i);
        sink(std::span<const double>(ys, m));
        done += m;
    }
}

/// A plain CSV reader: 1 MiB blocks with fread, memchr for lines, std::from_chars for the two
/// columns, values into chunk-sized buffers. Returns the rows read.
template <class Sink>
std::uint64_t ref_csv(const fs::path& file, std::size_t chunk, Sink& sink_a, Sink& sink_b) {
    std::FILE* f = std::fopen(file.c_str(), "rb");
    if (!f) throw std::runtime_error("cannot open " + file.string());
    static std::vector<char> buf(std::size_t{1} << 20);
    double* a = scratch(0, chunk);
    double* b = scratch(1, chunk);
    std::size_t begin = 0, end = 0, m = 0;
    std::uint64_t rows = 0;
    bool eof = false, header = true;
    while (true) {
        const char* s = buf.data() + begin;
        const char* nl = static_cast<const char*>(std::memchr(s, '\n', end - begin));
        if (!nl) {
            if (eof) break; // the generated file ends with a newline
            const std::size_t left = end - begin;
            std::memmove(buf.data(), s, left);
            begin = 0;
            end = left;
            const std::size_t got = std::fread(buf.data() + end, 1, buf.size() - end, f);
            eof = got == 0;
            end += got;
            continue;
        }
        begin = static_cast<std::size_t>(nl - buf.data()) + 1;
        if (header) {
            header = false;
            continue;
        }
        const auto r1 = std::from_chars(s, nl, a[m]);
        if (r1.ec != std::errc() || r1.ptr == nl || *r1.ptr != ',')
            throw std::runtime_error("reference CSV parse error");
        const auto r2 = std::from_chars(r1.ptr + 1, nl, b[m]);
        if (r2.ec != std::errc()) throw std::runtime_error("reference CSV parse error");
        ++rows;
        if (++m == chunk) {
            sink_a(std::span<const double>(a, m));
            sink_b(std::span<const double>(b, m));
            m = 0;
        }
    }
    if (m > 0) {
        sink_a(std::span<const double>(a, m));
        sink_b(std::span<const double>(b, m));
    }
    std::fclose(f);
    return rows;
}

// ---------------------------------------------------------------------------------------------
// Graphs: TOML text in temporary files

std::string toml_real(double v) {
    char text[64];
    std::snprintf(text, sizeof text, "%.17g", v);
    std::string s(text);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
}

std::string constant_block(const std::string& name, std::uint64_t n) {
    return "[blocks." + name + "]\ntype = \"constant\"\nvalue = " + toml_real(constant_value) +
           "\nsamples = " + std::to_string(n) + "\nsample_rate_hz = 1000.0\n\n";
}

std::string sine_block(const std::string& name, const SineParams& s, std::uint64_t n) {
    return "[blocks." + name + "]\ntype = \"sine\"\nsample_rate_hz = " + toml_real(s.rate) +
           "\namplitude = " + toml_real(s.amplitude) +
           "\nfrequency_hz = " + toml_real(s.frequency) + "\nphase_rad = " + toml_real(s.phase) +
           "\noffset = " + toml_real(s.offset) + "\nsamples = " + std::to_string(n) + "\n\n";
}

std::string chain_blocks() {
    const ChainParams p;
    return "[blocks.g1]\ntype = \"gain\"\nk = " + toml_real(p.k1) +
           "\n\n[blocks.o1]\ntype = \"offset\"\nc = " + toml_real(p.c1) +
           "\n\n[blocks.g2]\ntype = \"gain\"\nk = " + toml_real(p.k2) +
           "\n\n[blocks.o2]\ntype = \"offset\"\nc = " + toml_real(p.c2) +
           "\n\n[blocks.g3]\ntype = \"gain\"\nk = " + toml_real(p.k3) + "\n\n";
}

/// A block with no parameters.
std::string plain_block(const std::string& name, const std::string& type) {
    return "[blocks." + name + "]\ntype = \"" + type + "\"\n\n";
}

std::string graph_header(const std::string& name, const std::vector<std::string>& connections) {
    std::string s = "[graph]\nname = \"" + name + "\"\nconnections = [\n";
    for (const auto& c : connections) s += "  \"" + c + "\",\n";
    return s + "]\n\n";
}

enum class Shape { source_null, chain, mixed, sine_chain, sine_product, csv };

/// The graph for a benchmark; `sink` is "null" when timed, "stats" when verified.
std::string graph_text(Shape shape, std::uint64_t n, const std::string& sink,
                       const fs::path& csv_file = {}) {
    switch (shape) {
    case Shape::source_null:
        return graph_header("source -> null", {"src -> sink"}) + constant_block("src", n) +
               plain_block("sink", sink);
    case Shape::chain:
        return graph_header("5 trivial blocks", {"src -> g1 -> o1 -> g2 -> o2 -> g3 -> sink"}) +
               constant_block("src", n) + chain_blocks() + plain_block("sink", sink);
    case Shape::mixed: {
        const MixedParams p;
        return graph_header("5 mixed blocks", {"src -> so -> p -> c", "c.out -> u -> g -> sink"}) +
               constant_block("src", n) +
               "[blocks.so]\ntype = \"scale_offset\"\nscale = " + toml_real(p.scale) +
               "\noffset = " + toml_real(p.offset) +
               "\n\n[blocks.p]\ntype = \"polynomial\"\ncoefficients = [" + toml_real(p.c0) + ", " +
               toml_real(p.c1) + ", " + toml_real(p.c2) + "]\ncentre = " + toml_real(p.centre) +
               "\n\n[blocks.c]\ntype = \"clip\"\nmin = " + toml_real(p.lo) +
               "\nmax = " + toml_real(p.hi) +
               "\n\n[blocks.u]\ntype = \"unit_convert\"\nfrom = \"deg/s\"\nto = \"rad/s\"\n\n"
               "[blocks.g]\ntype = \"gain\"\nk = " +
               toml_real(p.k) + "\n\n" + plain_block("sink", sink);
    }
    case Shape::sine_chain:
        return graph_header("sine, 5 trivial blocks",
                            {"src -> g1 -> o1 -> g2 -> o2 -> g3 -> sink"}) +
               sine_block("src", sine_a, n) + chain_blocks() + plain_block("sink", sink);
    case Shape::sine_product:
        return graph_header("sine x sine", {"sa -> m.a", "sb -> m.b", "m -> sink"}) +
               sine_block("sa", sine_a, n) + sine_block("sb", sine_b, n) +
               plain_block("m", "multiply") + plain_block("sink", sink);
    case Shape::csv:
        return graph_header("csv", {"csv.a -> sink", "csv.b -> sink_b"}) +
               "[blocks.csv]\ntype = \"csv_source\"\npath = '" + csv_file.string() +
               "'\ncolumns = [\"a\", \"b\"]\nsample_rate_hz = 100.0\n\n" +
               plain_block("sink", sink) + plain_block("sink_b", sink);
    }
    return {};
}

/// Files under the system temp folder, removed at exit (also on an error).
class TempFiles {
public:
    TempFiles()
        : dir_(fs::temp_directory_path() /
               ("sensorflow_bench_runtime_" + std::to_string(::getpid()))) {
        fs::create_directories(dir_);
    }
    ~TempFiles() {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }
    fs::path path(const std::string& name) const { return dir_ / name; }
    fs::path write(const std::string& name, const std::string& text) const {
        const fs::path p = path(name);
        std::ofstream(p) << text;
        return p;
    }

private:
    fs::path dir_;
};

/// `rows` rows of two columns with 6 decimals, like a logged accelerometer axis and temperature.
void write_csv(const fs::path& file, std::uint64_t rows) {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    if (!f) throw std::runtime_error("cannot write " + file.string());
    std::vector<char> out;
    out.reserve((1 << 20) + 128);
    const char header[] = "a,b\n";
    out.insert(out.end(), header, header + 4);
    char cell[64];
    for (std::uint64_t r = 0; r < rows; ++r) {
        const double t = static_cast<double>(r) * 1e-3;
        const double a = 9.81 * std::sin(2.0 * t) + 0.01 * std::cos(97.0 * t);
        const double b = 25.0 + 5.0 * std::sin(0.01 * t);
        const double values[2] = {a, b};
        for (int c = 0; c < 2; ++c) {
            const auto res =
                std::to_chars(cell, cell + sizeof cell, values[c], std::chars_format::fixed, 6);
            out.insert(out.end(), cell, res.ptr);
            out.push_back(c == 0 ? ',' : '\n');
        }
        if (out.size() >= (1 << 20)) {
            std::fwrite(out.data(), 1, out.size(), f);
            out.clear();
        }
    }
    std::fwrite(out.data(), 1, out.size(), f);
    std::fclose(f);
}

// ---------------------------------------------------------------------------------------------
// Running graphs

struct RuntimeRun {
    double seconds = 0.0;
    rt::RunResult result;
};

RuntimeRun run_graph(rt::PluginRegistry& registry, const fs::path& graph, std::size_t chunk) {
    rt::GraphRequest request;
    request.graph = graph;
    request.options.chunk_size = chunk;
    rt::Plan plan = rt::prepare_graph(request, registry); // untimed: parse, validate, start
    RuntimeRun run;
    const double t0 = thread_cpu_seconds();
    run.result = rt::execute(plan);
    run.seconds = thread_cpu_seconds() - t0;
    return run;
}

double figure(const rt::RunResult& r, const std::string& block, const std::string& name) {
    for (const auto& report : r.reports)
        if (report.block == block)
            for (const auto& f : report.figures)
                if (f.name == name) return f.value;
    throw std::runtime_error("block '" + block + "' reported no '" + name + "'");
}

bool close(double a, double b) {
    return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
}

/// Compares a `stats` sink's figures with the reference loop's.
void check_stats(const std::string& what, const rt::RunResult& r, const std::string& block,
                 const Stats& ref) {
    const double count = figure(r, block, "count"), mean = figure(r, block, "mean"),
                 min = figure(r, block, "min"), max = figure(r, block, "max");
    if (count != static_cast<double>(ref.count) || !close(mean, ref.mean()) || min != ref.min ||
        max != ref.max) {
        char text[512];
        std::snprintf(text, sizeof text,
                      "%s: runtime and reference disagree: count %.0f/%llu mean %.17g/%.17g "
                      "min %.17g/%.17g max %.17g/%.17g",
                      what.c_str(), count, static_cast<unsigned long long>(ref.count), mean,
                      ref.mean(), min, ref.min, max, ref.max);
        throw std::runtime_error(text);
    }
}

// ---------------------------------------------------------------------------------------------
// Measurements and the table

struct Options {
    fs::path plugins;
    int reps = 11;
    double scale = 1.0;
    std::vector<std::string> only; ///< groups to run: trivial, work, csv (default: all)
    bool runs(const std::string& group) const {
        return only.empty() || std::find(only.begin(), only.end(), group) != only.end();
    }
};

struct Measurement {
    double runtime = std::numeric_limits<double>::infinity();   // best seconds
    double reference = std::numeric_limits<double>::infinity(); // best seconds
    double passes = std::numeric_limits<double>::infinity();    // best seconds, when measured
};

/// Best of `reps`, the sides interleaved so that load changes hit them alike. Each runtime run's
/// sink must report `items` samples. `passes`, when given, is a second hand-written loop.
template <class Ref>
Measurement measure(rt::PluginRegistry& registry, const fs::path& graph, std::size_t chunk,
                    std::uint64_t items, int reps, Ref&& reference,
                    const std::function<void()>& passes = {}) {
    Measurement m;
    for (int r = 0; r < reps; ++r) {
        m.reference = std::min(m.reference, time_once(reference));
        if (passes) m.passes = std::min(m.passes, time_once(passes));
        const RuntimeRun run = run_graph(registry, graph, chunk);
        if (figure(run.result, "sink", "samples") != static_cast<double>(items))
            throw std::runtime_error(graph.filename().string() + ": the sink saw " +
                                     std::to_string(figure(run.result, "sink", "samples")) +
                                     " samples, not " + std::to_string(items));
        m.runtime = std::min(m.runtime, run.seconds);
    }
    return m;
}

void print_rule() {
    std::printf("%s\n", std::string(121, '-').c_str());
}

void print_head(const char* title, const char* extra = "", const char* extra2 = "") {
    std::printf("\n%s\n", title);
    print_rule();
    std::printf("%-26s %6s %9s %12s %13s %6s %14s %16s %11s\n", "benchmark", "chunk", "samples",
                "runtime M/s", "reference M/s", "ratio", "ns/sample/blk", extra, extra2);
    print_rule();
}

constexpr double none = std::numeric_limits<double>::quiet_NaN();

/// One row: M items/s for both, ratio reference/runtime time, and the runtime's extra cost per
/// item per block. The extras are printed in the last columns when given.
void print_row(const char* name, std::size_t chunk, std::uint64_t items, const Measurement& m,
               int blocks, double extra = none, double extra2 = none) {
    const double n = static_cast<double>(items);
    const double per_block = (m.runtime - m.reference) / (n * blocks) * 1e9;
    char text[2][32] = {"", ""};
    if (!std::isnan(extra)) std::snprintf(text[0], sizeof text[0], "%.3f", extra);
    if (!std::isnan(extra2)) std::snprintf(text[1], sizeof text[1], "%.2f", extra2);
    std::printf("%-26s %6zu %9.3g %12.1f %13.1f %6.2f %14.3f %16s %11s\n", name, chunk, n,
                n / m.runtime * 1e-6, n / m.reference * 1e-6, m.reference / m.runtime, per_block,
                text[0], text[1]);
}

fs::path default_plugin_folder() {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return (exe.parent_path() / SENSORFLOW_BENCH_PLUGIN_DIR).lexically_normal();
}

Options parse(int argc, char** argv) {
    Options o;
    o.plugins = default_plugin_folder();
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const bool has_value = i + 1 < argc;
        if (a == "--plugins" && has_value) {
            o.plugins = argv[++i];
        } else if (a == "--reps" && has_value) {
            o.reps = std::max(1, std::atoi(argv[++i]));
        } else if (a == "--scale" && has_value) {
            o.scale = std::atof(argv[++i]);
            if (!(o.scale > 0)) throw std::runtime_error("--scale must be positive");
        } else if (a == "--only" && has_value) {
            const std::string group = argv[++i];
            if (group != "trivial" && group != "work" && group != "csv")
                throw std::runtime_error("--only takes trivial, work or csv, not '" + group + "'");
            o.only.push_back(group);
        } else {
            std::printf("usage: sensorflow_bench_runtime [--plugins DIR] [--reps N] [--scale X] "
                        "[--only GROUP]...\n"
                        "  --plugins DIR  plugin folder (default: the build tree's, %s)\n"
                        "  --reps N       repetitions, best of N is kept (default 11;\n"
                        "                 two thirds of it for sine and CSV)\n"
                        "  --scale X      multiply every sample count by X (default 1)\n"
                        "  --only GROUP   run only this group (repeatable): trivial (constant "
                        "sources and\n"
                        "                 5 trivial blocks), work (sine chains), csv\n",
                        default_plugin_folder().c_str());
            std::exit(a == "--help" || a == "-h" ? 0 : 2);
        }
    }
    return o;
}

struct Goal {
    std::string what;
    double value, target;
    bool at_most; // value <= target; otherwise value >= target
};

int run(const Options& o) {
    const auto started = Clock::now();
    rt::PluginRegistry registry;
    registry.load(o.plugins, false);
    for (const auto& f : registry.failed())
        std::fprintf(stderr, "plugin %s failed: %s\n", f.file.c_str(), f.reason.c_str());
    for (const char* type :
         {"constant", "sine", "gain", "offset", "multiply", "csv_source", "null", "stats"})
        if (!registry.find(type))
            throw std::runtime_error(std::string("block type '") + type + "' not found in " +
                                     o.plugins.string() + " (build the plugins, or --plugins)");

    auto scaled = [&](double n) {
        return std::max<std::uint64_t>(1000, std::llround(n * o.scale));
    };
    const std::uint64_t n_trivial = scaled(1 << 23), n_sine = scaled(1 << 21),
                        csv_rows = scaled(3'000'000);
    const std::vector<std::size_t> chunks = {64, 256, 1024, 4096, 16384, 65536};
    const std::vector<std::size_t> few_chunks = {64, 4096, 65536};
    const std::size_t default_chunk = rt::default_chunk_size;
    const int reps = o.reps, slow_reps = std::max(1, (2 * o.reps + 2) / 3);

    TempFiles temp;
    const fs::path csv_file = temp.path("two_columns.csv");
    if (o.runs("csv")) write_csv(csv_file, csv_rows);

    std::printf("sensorflow_bench_runtime: runtime vs hand-written loops, thread CPU time, "
                "best of %d (%d for sine and CSV)\n",
                reps, slow_reps);
    std::printf("plugins: %s\nload average at start: %s (%ld CPUs)\n", o.plugins.c_str(),
                load_average().c_str(), ::sysconf(_SC_NPROCESSORS_ONLN));
    std::printf("ratio = reference time / runtime time (1 = as fast as the hand-written loop);\n"
                "ns/sample/blk = (t_runtime - t_reference) / (samples x blocks)\n");

    // Verification: each graph once with stats sinks, against the reference loops.
    {
        const std::uint64_t n = 100'003;
        const std::size_t chunk = 1000;
        auto verify = [&](const char* what, Shape shape, auto&& reference) {
            Stats ref;
            reference(n, chunk, ref);
            const auto run = run_graph(
                registry, temp.write("verify.toml", graph_text(shape, n, "stats")), chunk);
            check_stats(what, run.result, "sink", ref);
        };
        if (o.runs("trivial")) {
            verify("source -> null", Shape::source_null,
                   [](std::uint64_t k, std::size_t c, Stats& s) { ref_fill(k, c, s); });
            verify("5 trivial blocks", Shape::chain,
                   [](std::uint64_t k, std::size_t c, Stats& s) { ref_chain(k, c, s); });
            verify("5 trivial blocks (separate passes)", Shape::chain,
                   [](std::uint64_t k, std::size_t c, Stats& s) { ref_passes(k, c, s); });
            verify("5 mixed blocks", Shape::mixed,
                   [](std::uint64_t k, std::size_t c, Stats& s) { ref_mixed(k, c, s); });
        }
        if (o.runs("work")) {
            verify("sine, 5 blocks", Shape::sine_chain,
                   [](std::uint64_t k, std::size_t c, Stats& s) { ref_sine_chain(k, c, s); });
            verify("sine x sine", Shape::sine_product,
                   [](std::uint64_t k, std::size_t c, Stats& s) { ref_sine_product(k, c, s); });
        }
    }
    if (o.runs("csv")) {
        Stats ra, rb;
        const std::uint64_t rows = ref_csv(csv_file, default_chunk, ra, rb);
        if (rows != csv_rows) throw std::runtime_error("reference CSV reader: wrong row count");
        const auto run = run_graph(
            registry,
            temp.write("verify.toml", graph_text(Shape::csv, csv_rows, "stats", csv_file)),
            default_chunk);
        check_stats("csv column a", run.result, "sink", ra);
        check_stats("csv column b", run.result, "sink_b", rb);
    }
    std::printf("verified: every graph's count, mean, min and max match its reference loop\n");

    std::vector<Goal> goals;
    const fs::path g_source =
        temp.write("source_null.toml", graph_text(Shape::source_null, n_trivial, "null"));
    const fs::path g_chain = temp.write("chain.toml", graph_text(Shape::chain, n_trivial, "null"));

    // 1 and 2: constant -> null, and constant -> 5 trivial blocks -> null.
    if (o.runs("trivial")) {
        std::vector<Measurement> source_null(chunks.size()), chain(chunks.size());
        for (std::size_t c = 0; c < chunks.size(); ++c) {
            const std::size_t chunk = chunks[c];
            source_null[c] = measure(registry, g_source, chunk, n_trivial, reps, [&] {
                Discard d;
                ref_fill(n_trivial, chunk, d);
            });
            chain[c] = measure(
                registry, g_chain, chunk, n_trivial, reps,
                [&] {
                    Discard d;
                    ref_chain(n_trivial, chunk, d);
                },
                [&] {
                    Discard d;
                    ref_passes(n_trivial, chunk, d);
                });
        }
        print_head("source -> null: constant -> null vs a loop filling a chunk-sized buffer");
        for (std::size_t c = 0; c < chunks.size(); ++c)
            print_row("constant -> null", chunks[c], n_trivial, source_null[c], 1);
        print_head(
            "5 trivial blocks: constant -> gain -> offset -> gain -> offset -> gain -> null\n"
            "vs one fused loop (source fill + one fused pass per chunk); last column: vs 6 "
            "hand-written passes",
            "ns/blk over s->n", "vs passes");
        for (std::size_t c = 0; c < chunks.size(); ++c) {
            // The blocks' own cost: the chain minus the runtime's source -> null, per block.
            const double over_source = (chain[c].runtime - source_null[c].runtime) /
                                       (static_cast<double>(n_trivial) * 5) * 1e9;
            print_row("5 trivial blocks", chunks[c], n_trivial, chain[c], 5, over_source,
                      chain[c].passes / chain[c].runtime);
            if (chunks[c] == default_chunk) {
                goals.push_back({"5 trivial blocks, ratio at chunk 4096",
                                 chain[c].reference / chain[c].runtime, 0.8, false});
                goals.push_back({"5 trivial blocks, ns per sample per block at chunk 4096",
                                 (chain[c].runtime - chain[c].reference) /
                                     (static_cast<double>(n_trivial) * 5) * 1e9,
                                 0.5, true});
            }
        }
    }

    // 3: five blocks of other kinds, which the fused pass dispatches step by step.
    if (o.runs("trivial")) {
        const fs::path g_mixed =
            temp.write("mixed.toml", graph_text(Shape::mixed, n_trivial, "null"));
        print_head("5 mixed blocks: constant -> scale_offset -> polynomial -> clip -> "
                   "unit_convert -> gain -> null\nvs one fused loop (source fill + one fused pass)",
                   "");
        const Measurement m = measure(registry, g_mixed, default_chunk, n_trivial, reps, [&] {
            Discard d;
            ref_mixed(n_trivial, default_chunk, d);
        });
        print_row("5 mixed blocks", default_chunk, n_trivial, m, 5);
        goals.push_back(
            {"5 mixed blocks, ratio at chunk 4096", m.reference / m.runtime, 0.8, false});
    }

    // 4: blocks doing real work.
    if (o.runs("work")) {
        const fs::path g_sine_chain =
            temp.write("sine_chain.toml", graph_text(Shape::sine_chain, n_sine, "null"));
        const fs::path g_product =
            temp.write("sine_product.toml", graph_text(Shape::sine_product, n_sine, "null"));
        print_head(
            "real work: sine -> 5 trivial blocks -> null, and sine x sine -> multiply -> null\n"
            "vs one fused loop each (sin per sample, as the sine block computes it)",
            "");
        for (std::size_t chunk : few_chunks) {
            const Measurement m = measure(registry, g_sine_chain, chunk, n_sine, slow_reps, [&] {
                Discard d;
                ref_sine_chain(n_sine, chunk, d);
            });
            print_row("sine -> 5 trivial blocks", chunk, n_sine, m, 5);
            if (chunk == default_chunk)
                goals.push_back({"sine -> 5 trivial blocks, ratio at chunk 4096",
                                 m.reference / m.runtime, 0.9, false});
        }
        for (std::size_t chunk : few_chunks) {
            const Measurement m = measure(registry, g_product, chunk, n_sine, slow_reps, [&] {
                Discard d;
                ref_sine_product(n_sine, chunk, d);
            });
            print_row("sine x sine -> multiply", chunk, n_sine, m, 1);
            if (chunk == default_chunk)
                goals.push_back({"sine x sine -> multiply, ratio at chunk 4096",
                                 m.reference / m.runtime, 0.9, false});
        }
    }

    // 3: CSV.
    if (o.runs("csv")) {
        const fs::path g_csv =
            temp.write("csv.toml", graph_text(Shape::csv, csv_rows, "null", csv_file));
        std::printf("\nCSV file: %llu rows x 2 columns, %.1f MB (6 decimals)",
                    static_cast<unsigned long long>(csv_rows),
                    static_cast<double>(fs::file_size(csv_file)) * 1e-6);
        print_head(
            "\ncsv_source (2 columns) -> 2 null sinks vs a plain fread + std::from_chars loop\n"
            "(figures in M rows/s; ns/sample/blk is per row)",
            "");
        for (std::size_t chunk : few_chunks) {
            const Measurement m = measure(registry, g_csv, chunk, csv_rows, slow_reps, [&] {
                Discard da, db;
                ref_csv(csv_file, chunk, da, db);
            });
            print_row("csv_source, 2 columns", chunk, csv_rows, m, 1);
            if (chunk == default_chunk)
                goals.push_back({"csv_source vs from_chars loop, ratio at chunk 4096",
                                 m.reference / m.runtime, 0.8, false});
        }
    }

    std::printf("\ngoals\n");
    print_rule();
    for (const Goal& g : goals)
        std::printf("%-60s %8.3f  %s %.2f  %s\n", g.what.c_str(), g.value,
                    g.at_most ? "<=" : ">=", g.target,
                    (g.at_most ? g.value <= g.target : g.value >= g.target) ? "met" : "MISSED");
    print_rule();
    std::printf("load average at end: %s; total time %.1f s\n", load_average().c_str(),
                seconds_since(started));
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    try {
        return run(parse(argc, argv));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sensorflow_bench_runtime: %s\n", e.what());
        return 1;
    }
}
