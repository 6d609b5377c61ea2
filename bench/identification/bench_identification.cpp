// Overlapping Allan deviation of 8 h at 100 Hz (2.88 million samples) at every octave cluster
// time: (a) the analysis library's allan_deviation(), (b) the allan sink in the runtime
// (binary_source -> allan, minus binary_source -> null), (c) the simplest numpy implementation
// (allan_numpy.py, run through std::system, timing itself). Prints the times and ratios and checks
// that the three agree.
//
//   sensorflow_bench_identification [--hours H] [--rate HZ] [--no-python] [--plugins DIR]
#include "runtime/executor.hpp"
#include "runtime/session.hpp"

#include <sensorflow/identification/allan_deviation.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
namespace rt = sensorflow::runtime;
namespace id = sensorflow::identification;

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

} // namespace

int main(int argc, char** argv) {
    double hours = 8.0, rate = 100.0;
    bool python = true;
    fs::path plugins;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--hours" && i + 1 < argc)
            hours = std::stod(argv[++i]);
        else if (a == "--rate" && i + 1 < argc)
            rate = std::stod(argv[++i]);
        else if (a == "--no-python")
            python = false;
        else if (a == "--plugins" && i + 1 < argc)
            plugins = argv[++i];
        else {
            std::fprintf(stderr,
                         "usage: %s [--hours H] [--rate HZ] [--no-python] [--plugins DIR]\n",
                         argv[0]);
            return 2;
        }
    }
    std::error_code ec;
    if (plugins.empty())
        plugins =
            fs::read_symlink("/proc/self/exe", ec).parent_path() / SENSORFLOW_BENCH_PLUGIN_DIR;
    const auto n = static_cast<std::size_t>(std::llround(hours * 3600.0 * rate));
    std::printf("overlapping Allan deviation, %zu samples (%.1f h at %.0f Hz), every octave\n", n,
                hours, rate);

    // White rate noise plus a rate random walk, in deg/s.
    std::vector<double> y(n);
    std::mt19937_64 rng(1);
    std::normal_distribution<double> n01;
    double rw = 0.0;
    for (auto& v : y) {
        rw += 1e-5 * n01(rng);
        v = 0.5 + 0.01 * n01(rng) + rw;
    }
    const fs::path dir = fs::temp_directory_path() / ("sensorflow-bench-identification-" +
                                                      std::to_string(std::random_device{}()));
    fs::create_directories(dir);
    const fs::path data = dir / "gyro.f64";
    std::ofstream(data, std::ios::binary)
        .write(reinterpret_cast<const char*>(y.data()),
               static_cast<std::streamsize>(n * sizeof(double)));

    // (a) library.
    double t_lib = 1e300;
    id::AllanCurve curve;
    for (int r = 0; r < 3; ++r) {
        const double t0 = now();
        curve = id::allan_deviation(y, rate);
        t_lib = std::min(t_lib, now() - t0);
    }
    std::printf("  library allan_deviation      %8.3f s  (%zu cluster times, up to m = %zu)\n",
                t_lib, curve.points.size(), curve.points.back().m);

    // (b) sink through the runtime.
    rt::PluginRegistry registry;
    registry.load(plugins, false);
    auto graph = [&](bool allan) {
        std::ostringstream g;
        g << "[graph]\nchunk_size = 4096\nconnections = [\"src.x -> " << (allan ? "allan" : "sink")
          << "\"]\n"
          << "[blocks.src]\ntype = \"binary_source\"\npath = \"gyro.f64\"\nchannels = "
             "[\"x\"]\nformat = \"float64\"\n"
          << "sample_rate_hz = " << rate << "\nunits = [\"deg/s\"]\n";
        if (allan)
            g << "[blocks.allan]\ntype = \"allan\"\npath = \"curve.csv\"\nmax_cluster_size = "
                 "1048576\nfit = false\n";
        else
            g << "[blocks.sink]\ntype = \"null\"\n";
        const fs::path file = dir / (allan ? "allan.toml" : "base.toml");
        std::ofstream(file) << g.str();
        return file;
    };
    auto run = [&](const fs::path& file) {
        rt::GraphRequest request;
        request.graph = file;
        request.options.output_dir = dir;
        rt::Plan plan = rt::prepare_graph(request, registry);
        const double t0 = now();
        rt::execute(plan);
        return now() - t0;
    };
    const fs::path g_allan = graph(true), g_base = graph(false);
    double t_sink = 1e300, t_base = 1e300;
    for (int r = 0; r < 3; ++r) {
        t_sink = std::min(t_sink, run(g_allan));
        t_base = std::min(t_base, run(g_base));
    }
    std::printf(
        "  allan sink in the runtime    %8.3f s  (graph %.3f s minus reading the file %.3f s)\n",
        t_sink - t_base, t_sink, t_base);
    // Agreement of sink and library.
    double worst = 0.0;
    {
        std::ifstream csv(dir / "curve.csv");
        std::string line;
        std::getline(csv, line);
        std::size_t k = 0;
        while (std::getline(csv, line) && k < curve.points.size()) {
            double tau = 0, m = 0, dev = 0;
            if (std::sscanf(line.c_str(), "%lf,%lf,%lf", &tau, &m, &dev) == 3)
                worst = std::max(worst, std::abs(dev / curve.points[k].deviation - 1.0));
            ++k;
        }
    }
    std::printf("  sink vs library: largest relative difference %.2e\n", worst);

    // (c) numpy.
    if (python) {
        const fs::path out = dir / "numpy.txt";
        const std::string cmd = "/usr/bin/python3 " + std::string(SENSORFLOW_BENCH_SCRIPT_DIR) +
                                "/allan_numpy.py " + data.string() + " " + std::to_string(rate) +
                                " > " + out.string();
        if (std::system(cmd.c_str()) == 0) {
            std::ifstream in(out);
            std::string word;
            double t_np = 0;
            in >> word >> t_np;
            double worst_np = 0;
            std::size_t m;
            double a;
            for (std::size_t k = 0; in >> m >> a && k < curve.points.size(); ++k)
                worst_np = std::max(worst_np, std::abs(a / curve.points[k].deviation - 1.0));
            std::printf(
                "  numpy (simplest, vectorised) %8.3f s  -> library %.1fx, sink %.1fx faster; "
                "largest relative difference %.2e\n",
                t_np, t_np / t_lib, t_np / (t_sink - t_base), worst_np);
        } else {
            std::printf("  numpy: /usr/bin/python3 with numpy not available, skipped\n");
        }
    }
    fs::remove_all(dir, ec);
    return 0;
}
