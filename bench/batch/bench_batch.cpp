// `sensorflow batch` on this machine: speed-up of -j 2 over -j 1 on a CPU-bound graph over 20
// recordings, the cost of one run beyond its samples (start to first sample), and whether memory
// stays flat over 100 runs in one process. Prints a table; the goals are in bench/README.md.
#include "runtime/batch.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <sys/resource.h>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;
namespace rt = sensorflow::runtime;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

long peak_rss_kb() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss;
}

void write_recording(const fs::path& file, std::size_t samples, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::vector<double> data(samples);
    for (double& v : data) v = noise(rng);
    std::ofstream(file, std::ios::binary)
        .write(reinterpret_cast<const char*>(data.data()),
               static_cast<std::streamsize>(data.size() * sizeof(double)));
}

// CPU-bound per sample: a sine generated and multiplied in, then a chain of arithmetic.
const char* graph_text = R"([graph]
connections = ["src.x -> mix.a", "carrier.out -> mix.b", "mix -> k1 -> k2 -> k3 -> st"]
[blocks.src]
type = "binary_source"
path = "unset.bin"
channels = ["x"]
sample_rate_hz = 1000.0
[blocks.carrier]
type = "sine"
sample_rate_hz = 1000.0
frequency_hz = 13.0
samples = 100000000
[blocks.mix]
type = "multiply"
[blocks.k1]
type = "gain"
k = 2.0
[blocks.k2]
type = "offset"
c = 1.0
[blocks.k3]
type = "gain"
k = 0.5
[blocks.st]
type = "stats"
)";

double run_batch(const rt::BatchRequest& request, const rt::PluginRegistry& registry) {
    const auto items = rt::plan_batch(request);
    rt::BatchProgress progress;
    const auto t0 = std::chrono::steady_clock::now();
    const auto results = rt::run_batch(request, items, registry, nullptr, progress);
    const double s = seconds_since(t0);
    for (const auto& r : results)
        if (r.status != rt::ItemStatus::done) {
            std::fprintf(stderr, "a run failed: %s\n", r.error.c_str());
            std::exit(1);
        }
    return s;
}

} // namespace

int main() {
    const fs::path dir =
        fs::temp_directory_path() / ("sensorflow_bench_batch_" + std::to_string(::getpid()));
    fs::create_directories(dir / "in");
    std::ofstream(dir / "graph.toml") << graph_text;
    rt::PluginRegistry registry;
    registry.load(SENSORFLOW_BENCH_PLUGIN_DIR);

    rt::BatchRequest request;
    request.graph = dir / "graph.toml";
    request.bind = "src.path";
    request.output_dir = dir / "out";

    // 1. Speed-up: 20 recordings of 2 M samples each.
    for (int i = 0; i < 20; ++i) {
        request.inputs.push_back(dir / "in" / ("big" + std::to_string(i) + ".bin"));
        write_recording(request.inputs.back(), 2'000'000, static_cast<unsigned>(i));
    }
    double best1 = 1e9, best2 = 1e9;
    for (int rep = 0; rep < 2; ++rep) {
        request.threads = 1;
        best1 = std::min(best1, run_batch(request, registry));
        request.threads = 2;
        best2 = std::min(best2, run_batch(request, registry));
    }

    // 2. Per-run cost beyond the samples: 200 runs of a 10-sample recording, -j 1.
    request.inputs.clear();
    for (int i = 0; i < 200; ++i) {
        request.inputs.push_back(dir / "in" / ("tiny" + std::to_string(i) + ".bin"));
        write_recording(request.inputs.back(), 10, static_cast<unsigned>(i));
    }
    request.threads = 1;
    const double tiny = run_batch(request, registry) / 200.0;

    // 3. Memory over 100 runs: peak RSS after 10, then after 100 (same process, -j 2).
    request.inputs.resize(10);
    request.threads = 2;
    run_batch(request, registry);
    const long rss10 = peak_rss_kb();
    request.output_dir = dir / "out100"; // 100 distinct names: links to the 20 big recordings
    std::vector<fs::path> hundred;
    for (int i = 0; i < 100; ++i) {
        const fs::path link = dir / "in" / ("m" + std::to_string(i) + ".bin");
        fs::create_symlink(dir / "in" / ("big" + std::to_string(i % 20) + ".bin"), link);
        hundred.push_back(link);
    }
    request.inputs = hundred;
    run_batch(request, registry);
    const long rss100 = peak_rss_kb();

    std::printf("sensorflow batch on %u hardware threads\n", std::thread::hardware_concurrency());
    std::printf("%-58s %10s\n", "measure", "value");
    std::printf("%-58s %10.3f s\n", "20 recordings x 2 M samples, -j 1 (best of 2)", best1);
    std::printf("%-58s %10.3f s\n", "20 recordings x 2 M samples, -j 2 (best of 2)", best2);
    std::printf("%-58s %10.2f x   (goal >= 1.8)\n", "speed-up -j 2 / -j 1", best1 / best2);
    std::printf("%-58s %10.2f ms  (goal < 5 ms)\n",
                "one run of a 10-sample recording, start to end", tiny * 1e3);
    std::printf("%-58s %10ld kB\n", "peak RSS after 10 runs", rss10);
    std::printf("%-58s %10ld kB  (flat: no growth per input)\n",
                "peak RSS after 100 more runs of 2 M samples", rss100);
    std::error_code ec;
    fs::remove_all(dir, ec);
}
