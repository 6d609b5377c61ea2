// sensorflow_bench_prefilters: samples per second of the 4th-order Butterworth block (the
// `butterworth` plugin block, 5 Hz at 100 Hz: two sections) through the real runtime, as ratios
// against (a) a hand-written biquad cascade over the same number of samples in the same run and
// (b) scipy.signal.sosfilt on the same filter (sosfilt_bench.py, if /usr/bin/python3 has scipy).
//
// Runtime side: a TOML graph `constant -> butterworth -> null` is written to a temporary file,
// planned with prepare_graph() (untimed) and run with execute() (timed); the same graph without
// the filter (`constant -> null`) is timed too, so that the block's own cost is the difference.
// Times are thread CPU seconds, best of N, the two sides interleaved.
//
//   sensorflow_bench_prefilters [--samples N] [--repeat R] [--chunk C] [--no-python]
#include "common/bench_harness.hpp"
#include "common/designed_sections.hpp"
#include "runtime/executor.hpp"
#include "runtime/session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <time.h>

namespace fs = std::filesystem;
namespace rt = sensorflow::runtime;

namespace {

using namespace sensorflow::bench;

// The filter is scipy.signal.butter(4, 5.0, fs=100.0, output='sos'); the hand loops take its
// sections from the block's own summary (designed_sections), so they run the very same
// coefficients.

/// The hand-written cascade: two biquads sample-major with their state in locals, the
/// recurrence reassociated so that one multiply-subtract stays on the loop-carried path:
/// y = ((b0 x + b1 x1) + q) - a1 y1, q' = b2 x1 - a2 y1.
double hand_cascade(const std::vector<Biquad>& s, std::size_t total, std::size_t chunk,
                    std::vector<double>& in, std::vector<double>& out) {
    double x1a = 0, y1a = 0, qa = 0, x1b = 0, y1b = 0, qb = 0;
    const Biquad A = s[0], B = s[1];
    double last = 0.0;
    for (std::size_t done = 0; done < total; done += chunk) {
        const std::size_t n = std::min(chunk, total - done);
        escape(in.data());
        for (std::size_t i = 0; i < n; ++i) {
            const double x = in[i];
            const double ya = ((A.b0 * x + A.b1 * x1a) + qa) - A.a1 * y1a;
            qa = A.b2 * x1a - A.a2 * y1a;
            x1a = x;
            y1a = ya;
            const double yb = ((B.b0 * ya + B.b1 * x1b) + qb) - B.a1 * y1b;
            qb = B.b2 * x1b - B.a2 * y1b;
            x1b = ya;
            y1b = yb;
            out[i] = yb;
        }
        escape(out.data());
        last = out[n - 1];
    }
    return last;
}

/// The same cascade on three channels interleaved in one array (x0 y0 z0 x1 ...), as one would
/// write it by hand for a 3-axis sensor: the channel loop inside the sample loop, states in
/// small arrays the compiler keeps in registers.
double hand_cascade_3(const std::vector<Biquad>& s, std::size_t total, std::size_t chunk,
                      std::vector<double>& in, std::vector<double>& out) {
    double x1a[3] = {}, y1a[3] = {}, qa[3] = {}, x1b[3] = {}, y1b[3] = {}, qb[3] = {};
    const Biquad A = s[0], B = s[1];
    double last = 0.0;
    for (std::size_t done = 0; done < total; done += chunk) {
        const std::size_t n = std::min(chunk, total - done);
        escape(in.data());
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t c = 0; c < 3; ++c) {
                const double x = in[3 * i + c];
                const double ya = ((A.b0 * x + A.b1 * x1a[c]) + qa[c]) - A.a1 * y1a[c];
                qa[c] = A.b2 * x1a[c] - A.a2 * y1a[c];
                x1a[c] = x;
                y1a[c] = ya;
                const double yb = ((B.b0 * ya + B.b1 * x1b[c]) + qb[c]) - B.a1 * y1b[c];
                qb[c] = B.b2 * x1b[c] - B.a2 * y1b[c];
                x1b[c] = ya;
                y1b[c] = yb;
                out[3 * i + c] = yb;
            }
        escape(out.data());
        last = out[3 * n - 1];
    }
    return last;
}

struct Options {
    std::size_t samples = std::size_t{1} << 24;
    int repeat = 5;
    std::size_t chunk = 4096;
    bool python = true;
    fs::path plugins;
};

std::string graph_text(std::size_t samples, bool filter) {
    std::string g = "[graph]\nconnections = [\"src -> ";
    g += filter ? "lp -> sink\"]\n" : "sink\"]\n";
    g += "[blocks.src]\ntype = \"constant\"\nvalue = 1.0\nsample_rate_hz = 100.0\nsamples = " +
         std::to_string(samples) + "\n";
    if (filter) g += "[blocks.lp]\ntype = \"butterworth\"\norder = 4\ncutoff_hz = 5.0\n";
    g += "[blocks.sink]\ntype = \"null\"\n";
    return g;
}

// Three constant channels merged into one 3-channel stream, with or without the filter.
std::string graph_text_3(std::size_t samples, bool filter) {
    std::string g = "[graph]\nconnections = [\"x -> m.x\", \"y -> m.y\", \"z -> m.z\", \"m -> ";
    g += filter ? "lp -> sink\"]\n" : "sink\"]\n";
    for (const char* axis : {"x", "y", "z"})
        g += std::string("[blocks.") + axis +
             "]\ntype = \"constant\"\nvalue = 1.0\nsample_rate_hz = 100.0\nsamples = " +
             std::to_string(samples) + "\n";
    g += "[blocks.m]\ntype = \"merge\"\nchannels = [\"x\", \"y\", \"z\"]\n";
    if (filter) g += "[blocks.lp]\ntype = \"butterworth\"\norder = 4\ncutoff_hz = 5.0\n";
    g += "[blocks.sink]\ntype = \"null\"\n";
    return g;
}

} // namespace

int main(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "%s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--samples")
            o.samples = std::stoull(next());
        else if (a == "--repeat")
            o.repeat = std::stoi(next());
        else if (a == "--chunk")
            o.chunk = std::stoull(next());
        else if (a == "--no-python")
            o.python = false;
        else if (a == "--plugins")
            o.plugins = next();
        else {
            std::fprintf(stderr,
                         "usage: %s [--samples N] [--repeat R] [--chunk C] [--no-python] "
                         "[--plugins DIR]\n",
                         argv[0]);
            return 2;
        }
    }
    std::error_code ec;
    if (o.plugins.empty())
        o.plugins =
            fs::read_symlink("/proc/self/exe", ec).parent_path() / SENSORFLOW_BENCH_PLUGIN_DIR;

    rt::PluginRegistry registry;
    registry.load(o.plugins, false);
    const fs::path dir = fs::temp_directory_path() /
                         ("sensorflow-bench-prefilters-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir);
    auto plan_of = [&](bool filter) {
        const fs::path file = dir / (filter ? "filter.toml" : "base.toml");
        std::ofstream(file) << graph_text(o.samples, filter);
        return file;
    };
    auto plan_of_3 = [&](bool filter) {
        const fs::path file = dir / (filter ? "filter3.toml" : "base3.toml");
        std::ofstream(file) << graph_text_3(o.samples, filter);
        return file;
    };
    auto run_once = [&](const fs::path& file) {
        rt::GraphRequest request;
        request.graph = file;
        request.options.chunk_size = o.chunk;
        request.options.output_dir = dir;
        rt::Plan plan = rt::prepare_graph(request, registry); // untimed
        const double t0 = thread_cpu_seconds();
        const rt::RunResult r = rt::execute(plan);
        const double t = thread_cpu_seconds() - t0;
        escape(&r);
        return t;
    };
    const fs::path filter_graph = plan_of(true), base_graph = plan_of(false);
    const fs::path filter_graph_3 = plan_of_3(true), base_graph_3 = plan_of_3(false);

    // The block's sections, read from its summary, so the hand loop uses identical coefficients.
    const std::vector<Biquad> sections = designed_sections(registry, filter_graph, "lp");
    if (sections.size() != 2) {
        std::fprintf(stderr, "expected 2 sections from the butterworth block, got %zu\n",
                     sections.size());
        return 1;
    }

    std::vector<double> in(o.chunk, 1.0), out(o.chunk, 0.0);
    std::vector<double> in3(3 * o.chunk, 1.0), out3(3 * o.chunk, 0.0);
    double best_hand = 1e300, best_graph = 1e300, best_base = 1e300;
    double best_hand_3 = 1e300, best_graph_3 = 1e300, best_base_3 = 1e300;
    double sink = 0.0, sink_3 = 0.0;
    for (int r = 0; r < o.repeat; ++r) {
        double t0 = thread_cpu_seconds();
        sink += hand_cascade(sections, o.samples, o.chunk, in, out);
        best_hand = std::min(best_hand, thread_cpu_seconds() - t0);
        best_graph = std::min(best_graph, run_once(filter_graph));
        best_base = std::min(best_base, run_once(base_graph));
        t0 = thread_cpu_seconds();
        sink_3 += hand_cascade_3(sections, o.samples, o.chunk, in3, out3);
        best_hand_3 = std::min(best_hand_3, thread_cpu_seconds() - t0);
        best_graph_3 = std::min(best_graph_3, run_once(filter_graph_3));
        best_base_3 = std::min(best_base_3, run_once(base_graph_3));
    }
    fs::remove_all(dir, ec);
    // The steady-state output of a unit DC-gain low-pass fed 1.0 is 1.0.
    if (std::abs(sink / o.repeat - 1.0) > 1e-9 || std::abs(sink_3 / o.repeat - 1.0) > 1e-9) {
        std::fprintf(stderr, "hand loop check failed: %.17g\n", sink / o.repeat);
        return 1;
    }

    const double n = static_cast<double>(o.samples);
    const double block_s = std::max(best_graph - best_base, 1e-12);
    const double hand_rate = n / best_hand, block_rate = n / block_s, graph_rate = n / best_graph;

    double scipy_rate = std::nan("");
    std::string scipy_command;
    if (o.python) {
        scipy_command = "/usr/bin/python3 " + std::string(SENSORFLOW_BENCH_SCRIPT_DIR) +
                        "/sosfilt_bench.py " + std::to_string(o.samples) + " " +
                        std::to_string(o.repeat);
        if (std::FILE* p = ::popen((scipy_command + " 2>/dev/null").c_str(), "r")) {
            char line[256];
            while (std::fgets(line, sizeof line, p))
                std::sscanf(line, "sosfilt_samples_per_s %lf", &scipy_rate);
            ::pclose(p);
        }
    }

    std::printf(
        "4th-order Butterworth (2 sections), %zu samples, chunk %zu, best of %d (thread CPU)\n",
        o.samples, o.chunk, o.repeat);
    std::printf("%-52s %14s %10s\n", "measurement", "Msamples/s", "ratio");
    std::printf("%-52s %14.1f %10s\n", "hand-written biquad cascade (reference)", hand_rate / 1e6,
                "1.00");
    std::printf("%-52s %14.1f %10.2f\n", "butterworth block via runtime (graph - source/sink)",
                block_rate / 1e6, block_rate / hand_rate);
    std::printf("%-52s %14.1f %10.2f\n", "whole graph constant -> butterworth -> null",
                graph_rate / 1e6, graph_rate / hand_rate);
    if (!std::isnan(scipy_rate)) {
        std::printf("%-52s %14.1f %10.2f\n", "scipy.signal.sosfilt (same filter)", scipy_rate / 1e6,
                    scipy_rate / hand_rate);
        std::printf("block / scipy sosfilt: %.2f   (whole graph / scipy: %.2f)\n",
                    block_rate / scipy_rate, graph_rate / scipy_rate);
        std::printf("scipy command: %s\n", scipy_command.c_str());
    } else if (o.python) {
        std::printf("scipy: not measured (no /usr/bin/python3 with scipy)\n");
    }
    std::printf("goal: block / hand >= 0.90 -> %s\n",
                block_rate / hand_rate >= 0.9 ? "met" : "NOT met");

    // Three channels: rates in channel-samples per second (3 per sample).
    const double n3 = 3.0 * n;
    const double block_s_3 = std::max(best_graph_3 - best_base_3, 1e-12);
    const double hand_rate_3 = n3 / best_hand_3, block_rate_3 = n3 / block_s_3;
    std::printf("\n3 channels, the same filter on each (channel-samples/s)\n");
    std::printf("%-52s %14.1f %10s\n", "hand-written loop over interleaved x y z (reference)",
                hand_rate_3 / 1e6, "1.00");
    std::printf("%-52s %14.1f %10.2f\n", "3-channel butterworth block (graph - source/sink)",
                block_rate_3 / 1e6, block_rate_3 / hand_rate_3);
    std::printf("%-52s %14.1f %10.2f\n", "whole graph 3 x constant -> merge -> butterworth",
                n3 / best_graph_3 / 1e6, n3 / best_graph_3 / hand_rate_3);
    std::printf("goal: 3-channel block / hand >= 0.90 -> %s\n",
                block_rate_3 / hand_rate_3 >= 0.9 ? "met" : "NOT met");
    return 0;
}
