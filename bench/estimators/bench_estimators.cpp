// sensorflow_bench_estimators: the estimator blocks through the runtime against hand-written
// fixed-size Eigen filters on the same data, in the same run (thread CPU time, interleaved, best
// of N); the `kalman` block on an irregular stream against the same block on a uniform one; and
// statsmodels' Kalman filter on the same model and data (statsmodels_kf.py, run as a child
// process). Absolute speeds depend on the machine and its load; the goals in README.md are ratios.
//
// Each runtime measurement is real: the plugins are loaded from the build tree, each graph is TOML
// text written to a temporary file, prepare_graph() plans it (untimed) and execute() runs it
// (timed, its buffer set-up included). Before timing, each graph runs once into a `stats` sink
// whose count, mean, min and max are compared with the hand-written filter's.
#include "common/bench_harness.hpp"
#include "common/designed_sections.hpp"
#include "paper_chain.hpp"
#include "runtime/executor.hpp"
#include "runtime/session.hpp"
#include "runtime/toml_value.hpp"

#include <sensorflow/estimation/kalman_filter.hpp>
#include <sensorflow/estimation/model_toml.hpp>

#include <Eigen/Dense>
#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <time.h>
#include <unistd.h>

namespace fs = std::filesystem;
namespace rt = sensorflow::runtime;
namespace est = sensorflow::estimation;

namespace {

using namespace sensorflow::bench;

// ---------------------------------------------------------------------------------------------
// Harness (bench/common/bench_harness.hpp, and chunk-sized output buffers)

std::vector<double>& scratch(std::size_t size) {
    static std::vector<double> buffer;
    if (buffer.size() < size) buffer.resize(size);
    return buffer;
}

double relative_difference(double a, double b) {
    return std::abs(a - b) / std::max(1.0, std::abs(b));
}

// ---------------------------------------------------------------------------------------------
// Models: one TOML text per model, read both by the blocks and (for the hand-written filters'
// matrices) by the estimation library here, so both sides filter with the same Phi, Q, H, R.

/// 3 states: ramp (value, slope) and a Gauss-Markov process, both discretized for dt, plus white
/// measurement noise. Also the model statsmodels_kf.py builds when run on its own.
const char* const model_3 =
    "signal = [ { type = \"ramp\", name = \"ramp\", q = 1e-6, initial_variance = 100.0 } ]\n"
    "noise = [\n"
    "  { type = \"gauss_markov\", name = \"gm\", tau_s = 2.0, sigma = 0.05 },\n"
    "  { type = \"white\", variance = 1e-2 },\n"
    "]\n";

/// 6 states: a quadratic trend (3), the paper's 2-state ARMA offset (section 4.2), a Gauss-Markov
/// process (1), white measurement noise.
const char* const model_6 =
    "signal = [ { type = \"polynomial\", name = \"trend\", order = 2, q = 1e-6, "
    "initial_variance = 100.0 } ]\n"
    "noise = [\n"
    "  { type = \"arma\", name = \"offset\", phi = [[1.0, 1.0], [-0.5, 0.0]], g = [1.1, -0.5], "
    "variance = 0.01 },\n"
    "  { type = \"gauss_markov\", name = \"gm\", tau_s = 2.0, sigma = 0.05 },\n"
    "  { type = \"white\", variance = 1e-2 },\n"
    "]\n";

/// The paper's figure 4 offset model, for the pseudo-model EKF.
const char* const model_fig4 =
    "noise = [ { type = \"arma\", name = \"offset\", phi = [[1.0, 1.0], [-0.5, 0.0]], "
    "g = [1.1, -0.5], variance = 0.01 } ]\n";

est::Model parse_model(const std::string& body) {
    const std::string text = "[model]\n" + body;
    const toml::table doc = toml::parse(text, std::string_view("model.toml"));
    return est::model_from_value(rt::to_value(*doc.get("model"), "model.toml"));
}

template <int N>
struct LinearModel {
    using State = Eigen::Matrix<double, N, 1>;
    using Square = Eigen::Matrix<double, N, N>;
    using Row = Eigen::Matrix<double, 1, N>;
    Square phi, q, p0;
    Row h, hs;
    State x0;
    double r = 0.0;
};

template <int N>
LinearModel<N> matrices(const est::Model& model, double dt) {
    if (model.state_size() != static_cast<std::size_t>(N) || model.measurement_size() != 1)
        throw std::logic_error("model size does not match the hand-written filter");
    est::Matrix phi(N, N), q(N, N), h(1, N), hs(1, N);
    model.transition(dt, phi, q);
    model.measurement_matrix(0.0, h);
    model.signal_matrix(0.0, hs);
    LinearModel<N> m;
    m.phi = phi;
    m.q = q;
    m.h = h;
    m.hs = hs;
    m.r = model.measurement_covariance()(0, 0);
    m.x0 = model.initial_mean();
    m.p0 = model.initial_covariance(dt);
    return m;
}

// ---------------------------------------------------------------------------------------------
// Hand-written filters: what a programmer writes for one known model, sizes fixed at compile
// time, the textbook equations, no diagnostics.

/// Kalman filter, scalar measurement: predict, then the Joseph-form update
/// P = (I - K H) P (I - K H)' + K R K'. Outputs the signal estimate H_signal x_k|k.
template <int N, class Sink>
void hand_kalman(const LinearModel<N>& model, std::span<const double> z, std::size_t chunk,
                 Sink& sink) {
    using State = typename LinearModel<N>::State;
    using Square = typename LinearModel<N>::Square;
    const LinearModel<N> m = opaque(model);
    State x = m.x0;
    Square p = m.p0;
    double* out = scratch(chunk).data();
    for (std::size_t done = 0; done < z.size();) {
        const std::size_t count = std::min(chunk, z.size() - done);
        for (std::size_t i = 0; i < count; ++i) {
            x = m.phi * x;
            p = m.phi * p * m.phi.transpose() + m.q;
            const State ph = p * m.h.transpose();
            const double s = m.h.dot(ph) + m.r;
            const State k = ph / s;
            x += k * (z[done + i] - m.h.dot(x));
            const Square ikh = Square::Identity() - k * m.h;
            p = ikh * p * ikh.transpose() + m.r * k * k.transpose();
            out[i] = m.hs.dot(x);
        }
        sink(std::span<const double>(out, count));
        done += count;
    }
}

/// The pseudo-model EKF alone (paper_chain.hpp's EigenEkf), chunk after chunk.
template <class Sink>
void hand_ekf(const EkfModel& model, std::span<const double> z, std::size_t chunk, Sink& sink) {
    EigenEkf ekf(opaque(model));
    double* out = scratch(chunk).data();
    for (std::size_t done = 0; done < z.size();) {
        const std::size_t count = std::min(chunk, z.size() - done);
        for (std::size_t i = 0; i < count; ++i) out[i] = ekf.step(z[done + i]);
        sink(std::span<const double>(out, count));
        done += count;
    }
}

/// The estimation library's filter called directly (no runtime, no block), with either the
/// outputs the `kalman` block asks it for or only the signal: what the framework's filter costs
/// before any runtime overhead.
template <class Sink>
void library_kalman(const est::Model& model, double dt, std::span<const double> z,
                    std::size_t chunk, bool block_outputs, Sink& sink) {
    auto filter = est::make_filter(model, {.dt = dt});
    const std::size_t n = model.state_size();
    static std::vector<double> x, innovation, innovation_variance, nis, llf, signal, signal_std;
    for (auto* v : {&innovation, &innovation_variance, &nis, &llf, &signal, &signal_std})
        v->resize(chunk);
    x.resize(chunk * n);
    for (std::size_t done = 0; done < z.size();) {
        const std::size_t count = std::min(chunk, z.size() - done);
        est::FilterOutputs out;
        out.signal = std::span(signal).first(count);
        if (block_outputs) {
            out.state = std::span(x).first(count * n);
            out.innovation = std::span(innovation).first(count);
            out.innovation_variance = std::span(innovation_variance).first(count);
            out.nis = std::span(nis).first(count);
            out.log_likelihood = std::span(llf).first(count);
            out.signal_std = std::span(signal_std).first(count);
        }
        filter->run(z.subspan(done, count), out);
        sink(std::span<const double>(signal.data(), count));
        done += count;
    }
}

// ---------------------------------------------------------------------------------------------
// Data (deterministic: std::mt19937_64 and libstdc++'s normal_distribution)

struct Rng {
    std::mt19937_64 engine;
    std::normal_distribution<double> normal{0.0, 1.0};
    explicit Rng(std::uint64_t seed)
        : engine(seed) {}
    double operator()() { return normal(engine); }
};

/// Ramp + Gauss-Markov + white, at the given sample times.
std::vector<double> data_3(std::span<const double> times, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<double> z(times.size());
    double gm = 0.0, last_t = times.empty() ? 0.0 : times[0];
    for (std::size_t i = 0; i < times.size(); ++i) {
        const double a = std::exp(-(times[i] - last_t) / 2.0);
        gm = a * gm + 0.05 * std::sqrt(1.0 - a * a) * rng();
        z[i] = 0.5 + 0.2 * times[i] + gm + 0.1 * rng();
        last_t = times[i];
    }
    return z;
}

/// Quadratic trend + the paper's ARMA + Gauss-Markov + white, at rate_hz.
std::vector<double> data_6(std::size_t n, double rate_hz, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<double> z(n);
    const double a = std::exp(-1.0 / (2.0 * rate_hz));
    double gm = 0.0, b1 = 0.0, b2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double t = static_cast<double>(i) / rate_hz;
        const double e = 0.1 * rng();
        const double nb1 = b1 + b2 + 1.1 * e, nb2 = -0.5 * b1 - 0.5 * e;
        b1 = nb1;
        b2 = nb2;
        gm = a * gm + 0.05 * std::sqrt(1.0 - a * a) * rng();
        z[i] = 1.0 + 0.1 * t + 1e-3 * t * t + b1 + gm + 0.1 * rng();
    }
    return z;
}

/// A sensor of sensitivity 1 reading a signal (slow sine plus steps) with the figure 4 offset and
/// white noise of variance 1e-4.
std::vector<double> data_fig4(std::size_t n, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<double> z(n);
    double b1 = 0.0, b2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double t = static_cast<double>(i) * 0.01;
        const double signal = std::sin(0.5 * t) + ((i / 5000) % 2 ? 0.5 : 0.0);
        const double e = 0.1 * rng();
        const double nb1 = b1 + b2 + 1.1 * e, nb2 = -0.5 * b1 - 0.5 * e;
        b1 = nb1;
        b2 = nb2;
        z[i] = signal + b1 + 0.01 * rng();
    }
    return z;
}

/// Sample times of a clock that counts 1/4096 s ticks: the period jitters between 3, 4 and 5
/// ticks, and 0.5 % of the samples are lost (a gap of 8 ticks). Four distinct periods, all exact
/// in binary, so the filter's discretization cache (4 entries by default) hits after warm-up.
std::vector<double> tick_times(std::size_t n, std::uint64_t seed) {
    std::mt19937_64 engine(seed);
    std::uniform_int_distribution<int> pick(0, 999);
    std::vector<double> t(n);
    std::int64_t ticks = 0;
    for (std::size_t i = 0; i < n; ++i) {
        t[i] = static_cast<double>(ticks) / 4096.0;
        const int r = pick(engine);
        ticks += r < 5 ? 8 : r < 335 ? 3 : r < 670 ? 4 : 5;
    }
    return t;
}

/// The same kind of stream as it is often logged: microseconds written as decimal seconds
/// (6 decimals; period 900, 1000 or 1100 us, 0.5 % lost). Differences of such times are not
/// exactly equal in binary even when the periods are.
std::vector<std::int64_t> decimal_micros(std::size_t n, std::uint64_t seed) {
    std::mt19937_64 engine(seed);
    std::uniform_int_distribution<int> pick(0, 999);
    std::vector<std::int64_t> us(n);
    std::int64_t now = 1'000'000;
    for (std::size_t i = 0; i < n; ++i) {
        us[i] = now;
        const int r = pick(engine);
        now += r < 5 ? 2000 : r < 335 ? 900 : r < 670 ? 1000 : 1100;
    }
    return us;
}

// ---------------------------------------------------------------------------------------------
// Files and graphs

class TempFiles {
public:
    TempFiles()
        : dir_(fs::temp_directory_path() /
               ("sensorflow_bench_estimators_" + std::to_string(::getpid()))) {
        fs::create_directories(dir_);
    }
    ~TempFiles() {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }
    TempFiles(const TempFiles&) = delete;
    TempFiles& operator=(const TempFiles&) = delete;
    fs::path path(const std::string& name) const { return dir_ / name; }
    fs::path write(const std::string& name, const std::string& text) const {
        const fs::path p = path(name);
        std::ofstream out(p);
        out << text;
        if (!out) throw std::runtime_error("cannot write " + p.string());
        return p;
    }

private:
    fs::path dir_;
};

void write_binary(const fs::path& file, std::span<const double> values) {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    if (!f) throw std::runtime_error("cannot write " + file.string());
    const std::size_t written = std::fwrite(values.data(), sizeof(double), values.size(), f);
    std::fclose(f);
    if (written != values.size()) throw std::runtime_error("cannot write " + file.string());
}

/// `t,z` rows; `time` writes row i's time cell.
template <class TimeCell>
void write_csv(const fs::path& file, std::span<const double> z, TimeCell&& time) {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    if (!f) throw std::runtime_error("cannot write " + file.string());
    std::string out = "t,z\n";
    char cell[64];
    for (std::size_t i = 0; i < z.size(); ++i) {
        time(out, i);
        out.push_back(',');
        const auto r = std::to_chars(cell, cell + sizeof cell, z[i], std::chars_format::fixed, 6);
        out.append(cell, r.ptr);
        out.push_back('\n');
        if (out.size() >= (1u << 20)) {
            std::fwrite(out.data(), 1, out.size(), f);
            out.clear();
        }
    }
    std::fwrite(out.data(), 1, out.size(), f);
    if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + file.string());
}

std::string toml_path(const fs::path& p) {
    return "'" + p.string() + "'";
}

std::string graph_header(const std::string& name, const std::vector<std::string>& connections) {
    std::string s = "[graph]\nname = \"" + name + "\"\nconnections = [\n";
    for (const auto& c : connections) s += "  \"" + c + "\",\n";
    return s + "]\n\n";
}

std::string binary_source(const fs::path& file, double rate_hz) {
    char rate[64];
    std::snprintf(rate, sizeof rate, "%.17g", rate_hz);
    return "[blocks.src]\ntype = \"binary_source\"\npath = " + toml_path(file) +
           "\nchannels = [\"z\"]\nsample_rate_hz = " + rate + "\n\n";
}

/// With `timed`, the rows' times make the stream irregular; without, the same file is read as a
/// uniform stream at rate_hz (its time column unread).
std::string csv_source(const fs::path& file, bool timed, double rate_hz) {
    char rate[64];
    std::snprintf(rate, sizeof rate, "%.17g", rate_hz);
    return "[blocks.src]\ntype = \"csv_source\"\npath = " + toml_path(file) +
           "\ncolumns = [\"z\"]\n" +
           (timed ? std::string("time_column = \"t\"\n")
                  : "sample_rate_hz = " + std::string(rate)) +
           "\n\n";
}

std::string sink_block(const std::string& type) {
    return "[blocks.sink]\ntype = \"" + type + "\"\n\n";
}

std::string kalman_graph(const std::string& source, const std::string& model,
                         const std::string& sink) {
    return graph_header("kalman", {"src.z -> kf.in", "kf.signal -> sink"}) + source +
           "[blocks.kf]\ntype = \"kalman\"\noutputs = [\"signal\"]\n\n[blocks.kf.model]\n" + model +
           "\n" + sink_block(sink);
}

std::string source_graph(const std::string& source) {
    return graph_header("source", {"src.z -> sink"}) + source + sink_block("null");
}

std::string ekf_graph(const std::string& source, const std::string& sink) {
    return graph_header("pseudo-model", {"src.z -> ekf.in", "ekf.signal -> sink"}) + source +
           "[blocks.ekf]\ntype = \"pseudo_model_ekf\"\noutputs = [\"signal\"]\n"
           "signal_variance_per_step = 1e-3\nmeasurement_variance = 1e-4\nsensitivity = 1.0\n\n"
           "[blocks.ekf.model]\n" +
           model_fig4 + "\n" + sink_block(sink);
}

// ---------------------------------------------------------------------------------------------
// Running graphs

struct RuntimeRun {
    double seconds = 0.0;
    rt::RunResult result;
};

RuntimeRun run_graph(rt::PluginRegistry& registry, const fs::path& graph) {
    rt::GraphRequest request;
    request.graph = graph; // no chunk size given: the runtime's default
    rt::Plan plan = rt::prepare_graph(request, registry);
    RuntimeRun run;
    const double t0 = thread_cpu_seconds();
    run.result = rt::execute(plan);
    run.seconds = thread_cpu_seconds() - t0;
    return run;
}

std::optional<double> find_figure(const rt::RunResult& r, const std::string& block,
                                  const std::string& name) {
    for (const auto& report : r.reports)
        if (report.block == block)
            for (const auto& f : report.figures)
                if (f.name == name) return f.value;
    return std::nullopt;
}

double figure(const rt::RunResult& r, const std::string& block, const std::string& name) {
    if (auto v = find_figure(r, block, name)) return *v;
    throw std::runtime_error("block '" + block + "' reported no '" + name + "'");
}

/// Largest relative difference of a `stats` sink's mean, min and max from the hand-written
/// filter's; the counts must be equal.
double stats_difference(const std::string& what, const rt::RunResult& r, const Stats& ref) {
    const double count = figure(r, "sink", "count");
    if (count != static_cast<double>(ref.count))
        throw std::runtime_error(what + ": the graph produced " + std::to_string(count) +
                                 " samples, the reference " + std::to_string(ref.count));
    return std::max({relative_difference(figure(r, "sink", "mean"), ref.mean()),
                     relative_difference(figure(r, "sink", "min"), ref.min),
                     relative_difference(figure(r, "sink", "max"), ref.max)});
}

/// Named timed candidates, run interleaved (one of each per round) so that load changes hit
/// them alike; the best of the rounds is kept.
class Contest {
public:
    void add(std::string name, std::function<double()> timed, int rounds = -1) {
        entries_.push_back({std::move(name), std::move(timed), rounds, inf});
    }
    /// A graph whose null sink must see `samples` samples on every run.
    void add_graph(std::string name, rt::PluginRegistry& registry, fs::path graph,
                   std::uint64_t samples, int rounds = -1) {
        add(
            std::move(name),
            [&registry, graph, samples] {
                const RuntimeRun run = run_graph(registry, graph);
                const double seen = figure(run.result, "sink", "samples");
                if (seen != static_cast<double>(samples))
                    throw std::runtime_error(graph.filename().string() + ": the sink saw " +
                                             std::to_string(seen) + " samples, not " +
                                             std::to_string(samples));
                return run.seconds;
            },
            rounds);
    }
    template <class F>
    void add_loop(std::string name, F loop, int rounds = -1) {
        add(
            std::move(name),
            [loop] {
                const double t0 = thread_cpu_seconds();
                loop();
                return thread_cpu_seconds() - t0;
            },
            rounds);
    }
    void run(int rounds) {
        for (int r = 0; r < rounds; ++r)
            for (Entry& e : entries_)
                if (e.rounds < 0 || r < e.rounds) e.best = std::min(e.best, e.timed());
    }
    double best(const std::string& name) const {
        for (const Entry& e : entries_)
            if (e.name == name) return e.best;
        throw std::logic_error("no candidate " + name);
    }

private:
    static constexpr double inf = std::numeric_limits<double>::infinity();
    struct Entry {
        std::string name;
        std::function<double()> timed;
        int rounds;
        double best;
    };
    std::vector<Entry> entries_;
};

// ---------------------------------------------------------------------------------------------
// The table

constexpr double none = std::numeric_limits<double>::quiet_NaN();

struct Row {
    std::string what;
    std::string rate;      // "12.3" M samples/s, or empty
    std::string reference; // what it is compared with
    std::string ref_rate;
    double ratio = none;
    double goal = none; // ratio >= goal
    std::string note;
};

std::string msps(double samples, double seconds) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", samples / seconds * 1e-6);
    return text;
}

void print_rule() {
    std::printf("%s\n", std::string(132, '-').c_str());
}

void print_table(const std::vector<Row>& rows) {
    print_rule();
    std::printf("%-46s %8s  %-30s %8s %7s %7s  %s\n", "measurement", "M/s", "against", "M/s",
                "ratio", "goal", "");
    print_rule();
    for (const Row& r : rows) {
        char ratio[32] = "", goal[32] = "";
        if (!std::isnan(r.ratio)) std::snprintf(ratio, sizeof ratio, "%.2f", r.ratio);
        if (!std::isnan(r.goal)) std::snprintf(goal, sizeof goal, ">= %.1f", r.goal);
        std::string verdict = r.note;
        if (!std::isnan(r.goal) && !std::isnan(r.ratio))
            verdict = (r.ratio >= r.goal ? "met" : "MISSED") +
                      (r.note.empty() ? std::string() : "; " + r.note);
        std::printf("%-46s %8s  %-30s %8s %7s %7s  %s\n", r.what.c_str(), r.rate.c_str(),
                    r.reference.c_str(), r.ref_rate.c_str(), ratio, goal, verdict.c_str());
    }
    print_rule();
}

// ---------------------------------------------------------------------------------------------
// Options

struct Options {
    fs::path plugins;
    fs::path python;
    fs::path script;
    int reps = 5;
    std::size_t samples = std::size_t{1} << 21;
    bool chain_only = false;
};

fs::path exe_folder() {
    std::error_code ec;
    return fs::read_symlink("/proc/self/exe", ec).parent_path();
}

void usage(const Options& o, int code) {
    std::printf("usage: sensorflow_bench_estimators [--plugins DIR] [--reps N] [--samples N]\n"
                "                                   [--python PYTHON | --no-python] "
                "[--script FILE]\n"
                "  --plugins DIR    plugin folder (default: the build tree's, %s)\n"
                "  --reps N         rounds, best of N is kept (default 5; 3 for the decimal-time "
                "stream)\n"
                "  --samples N      samples per measurement (default 2097152)\n"
                "  --python PYTHON  interpreter with statsmodels for statsmodels_kf.py (default\n"
                "                   /usr/bin/python3 when it exists)\n"
                "  --no-python      skip statsmodels\n"
                "  --chain          only the paper's chain (low-pass, temperature correction, "
                "EKF)\n"
                "  --script FILE    statsmodels_kf.py (default: the source tree's)\n",
                o.plugins.c_str());
    std::exit(code);
}

Options parse(int argc, char** argv) {
    Options o;
    o.plugins = (exe_folder() / SENSORFLOW_BENCH_PLUGIN_DIR).lexically_normal();
    o.script = fs::path(SENSORFLOW_BENCH_SCRIPT_DIR) / "statsmodels_kf.py";
    if (fs::exists("/usr/bin/python3")) o.python = "/usr/bin/python3";
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const bool has_value = i + 1 < argc;
        if (a == "--plugins" && has_value) {
            o.plugins = argv[++i];
        } else if (a == "--reps" && has_value) {
            o.reps = std::max(1, std::atoi(argv[++i]));
        } else if (a == "--samples" && has_value) {
            o.samples = static_cast<std::size_t>(std::max(10'000LL, std::atoll(argv[++i])));
        } else if (a == "--python" && has_value) {
            o.python = argv[++i];
        } else if (a == "--chain") {
            o.chain_only = true;
        } else if (a == "--no-python") {
            o.python.clear();
        } else if (a == "--script" && has_value) {
            o.script = argv[++i];
        } else {
            usage(o, a == "--help" || a == "-h" ? 0 : 2);
        }
    }
    return o;
}

// ---------------------------------------------------------------------------------------------
// statsmodels

void write_model_text(const fs::path& file, const LinearModel<3>& m) {
    std::ofstream out(file);
    out.precision(17);
    auto put = [&](const char* name, const auto& matrix) {
        out << name;
        for (Eigen::Index i = 0; i < matrix.rows(); ++i)
            for (Eigen::Index j = 0; j < matrix.cols(); ++j) out << ' ' << matrix(i, j);
        out << '\n';
    };
    put("phi", m.phi);
    put("q", m.q);
    put("h", m.h);
    put("hs", m.hs);
    put("r", Eigen::Matrix<double, 1, 1>::Constant(m.r));
    put("x0", m.x0);
    put("p0", m.p0);
    if (!out) throw std::runtime_error("cannot write " + file.string());
}

/// The script's "name value" lines, or an empty map (with the reason in `why`).
std::map<std::string, std::string> run_script(const std::string& command, std::string& why) {
    std::map<std::string, std::string> values;
    std::FILE* p = ::popen((command + " 2>&1").c_str(), "r");
    if (!p) {
        why = "cannot start " + command;
        return values;
    }
    std::string output;
    char buf[4096];
    while (std::fgets(buf, sizeof buf, p)) output += buf;
    const int status = ::pclose(p);
    std::istringstream lines(output);
    std::string line;
    while (std::getline(lines, line)) {
        const auto space = line.find(' ');
        if (space != std::string::npos) values[line.substr(0, space)] = line.substr(space + 1);
    }
    if (status != 0 || !values.count("statsmodels_exact_samples_per_s")) {
        // The last line of a Python traceback is the error itself.
        std::string last;
        std::istringstream again(output);
        while (std::getline(again, line))
            if (!line.empty()) last = line;
        why = "the script failed" + (last.empty() ? std::string() : ": " + last.substr(0, 120));
        values.clear();
    }
    return values;
}

// ---------------------------------------------------------------------------------------------

// ---------------------------------------------------------------------------------------------
// The paper's chain: binary_source -> butterworth -> temperature_correction -> pseudo_model_ekf

/// Figure 4's signal and offset read by a sensor 2 % too sensitive, whose offset also drifts
/// with a temperature that swings 8 degC about 25 degC over the recording; interleaved z, T.
std::vector<double> chain_recording(std::size_t n, const std::vector<double>& offset_poly) {
    const std::vector<double> base = data_fig4(n, 5);
    std::vector<double> zt(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
        const double temperature =
            25.0 + 8.0 * std::sin(2.0 * std::numbers::pi * static_cast<double>(i) /
                                  static_cast<double>(n));
        double b = 0.0;
        for (std::size_t c = offset_poly.size(); c-- > 0;)
            b = b * (temperature - 25.0) + offset_poly[c];
        zt[2 * i] = 1.02 * base[i] + b;
        zt[2 * i + 1] = temperature;
    }
    return zt;
}

std::string chain_graph(const fs::path& data, const std::string& offset_poly,
                        const std::string& sink, bool reuse_covariance = true) {
    return graph_header("the paper's chain", {"src.z -> lp -> tc.in", "src.temp -> tc.temperature",
                                              "tc -> ekf.in", "ekf.signal -> sink"}) +
           "[blocks.src]\ntype = \"binary_source\"\npath = " + toml_path(data) +
           "\nchannels = [\"z\", \"temp\"]\nunits = [\"\", \"degC\"]\nsample_rate_hz = 100.0\n\n"
           "[blocks.lp]\ntype = \"butterworth\"\norder = 4\ncutoff_hz = 10.0\n\n"
           "[blocks.tc]\ntype = \"temperature_correction\"\nt_ref_degc = 25.0\noffset = " +
           offset_poly +
           "\nsensitivity = [1.02]\n\n"
           "[blocks.ekf]\ntype = \"pseudo_model_ekf\"\noutputs = [\"signal\"]\n"
           "signal_variance_per_step = 1e-3\nmeasurement_variance = 1e-4\nsensitivity = 1.0\n" +
           (reuse_covariance ? "" : "reuse_converged_covariance = false\n") +
           "\n[blocks.ekf.model]\n" + model_fig4 + "\n" + sink_block(sink);
}

void paper_chain_rows(rt::PluginRegistry& registry, const TempFiles& temp, std::size_t n, int reps,
                      std::vector<Row>& rows) {
    const std::size_t chunk = rt::default_chunk_size;
    const std::vector<double> offset_poly = {0.05, 0.01, -2e-4};
    const std::string offset_text = "[0.05, 0.01, -2e-4]";
    const fs::path data = temp.path("chain.f64");
    const std::vector<double> zt = chain_recording(n, offset_poly);
    write_binary(data, zt);
    std::vector<double> z(n), temperature(n);
    for (std::size_t i = 0; i < n; ++i) {
        z[i] = zt[2 * i];
        temperature[i] = zt[2 * i + 1];
    }
    const fs::path graph = temp.write("chain.toml", chain_graph(data, offset_text, "null"));
    ChainStages stages;
    const std::vector<Biquad> sections = designed_sections(registry, graph, "lp");
    if (sections.size() != 2)
        throw std::runtime_error("expected the butterworth block's 2 sections, read " +
                                 std::to_string(sections.size()));
    stages.sections = {sections[0], sections[1]};
    stages.t_ref = 25.0;
    stages.inv_k0 = 1.0 / 1.02; // as temperature_correction computes it
    stages.offset = offset_poly;
    const est::Model offset = parse_model(model_fig4);
    const EkfModel em = ekf_model(offset, 0.01, 1.0, 1e-3, 1e-4, offset.default_initial_variance());

    // Equal outputs: the two hand-written loops sample by sample, the graph by its statistics.
    std::vector<double> eigen_out, scalar_out;
    auto keep = [](std::vector<double>& into) {
        return [&into](std::span<const double> c) { into.insert(into.end(), c.begin(), c.end()); };
    };
    auto keep_eigen = keep(eigen_out), keep_scalar = keep(scalar_out);
    fused_chain<EigenEkf>(stages, em, z, temperature, chunk, keep_eigen);
    fused_chain<ScalarEkf>(stages, em, z, temperature, chunk, keep_scalar);
    double loops_apart = 0.0;
    for (std::size_t i = 0; i < n; ++i)
        loops_apart = std::max(loops_apart, relative_difference(scalar_out[i], eigen_out[i]));
    Stats ref;
    ref(scalar_out);
    const auto check = run_graph(
        registry, temp.write("chain_stats.toml", chain_graph(data, offset_text, "stats")));
    const double graph_apart =
        std::max(stats_difference("the paper's chain", check.result, ref),
                 stats_difference(
                     "the paper's chain, covariance recomputed",
                     run_graph(registry, temp.write("chain_stats_full.toml",
                                                    chain_graph(data, offset_text, "stats", false)))
                         .result,
                     ref));
    std::printf("the paper's chain: Eigen and scalar fused loops agree sample by sample to %.1e; "
                "the graph's mean, min and max agree with them to %.1e\n",
                loops_apart, graph_apart);
    if (!(loops_apart < 1e-9) || !(graph_apart < 1e-9))
        throw std::runtime_error("the paper's chain: the graph and the fused loops disagree");

    const fs::path source =
        temp.write("chain_source.toml",
                   graph_header("source", {"src.z -> sink", "src.temp -> sink2"}) +
                       "[blocks.src]\ntype = \"binary_source\"\npath = " + toml_path(data) +
                       "\nchannels = [\"z\", \"temp\"]\nsample_rate_hz = 100.0\n\n" +
                       sink_block("null") + "[blocks.sink2]\ntype = \"null\"\n");
    const auto nn = static_cast<std::uint64_t>(n);
    Contest c;
    c.add_graph("graph", registry, graph, nn);
    c.add_graph("graph, recomputed", registry,
                temp.write("chain_full.toml", chain_graph(data, offset_text, "null", false)), nn);
    c.add_graph("source", registry, source, nn);
    c.add_loop("eigen", [&] {
        Discard d;
        fused_chain<EigenEkf>(stages, em, z, temperature, chunk, d);
    });
    c.add_loop("scalar", [&] {
        Discard d;
        fused_chain<ScalarEkf>(stages, em, z, temperature, chunk, d);
    });
    est::PseudoModelOptions library_options;
    library_options.dt = 0.01;
    library_options.signal_variance_per_step = 1e-3;
    library_options.measurement_variance = 1e-4;
    library_options.reuse_fixed_point = false; // the kernel against the loop, step for step
    c.add_loop("library", [&] {
        Discard d;
        const auto filter = est::make_pseudo_model_filter(offset, library_options);
        chain_into_library(stages, *filter, z, temperature, chunk, d);
    });
    c.run(reps);
    const double s = static_cast<double>(n);
    rows.push_back({"the paper's chain (graph): lp -> tc -> ekf", msps(s, c.best("graph")),
                    "fused loop, scalar-sparse EKF", msps(s, c.best("scalar")),
                    c.best("scalar") / c.best("graph"), 0.8,
                    "binary_source (z, T) -> butterworth 4 -> temperature_correction -> "
                    "pseudo_model_ekf -> null"});
    rows.push_back({"  the same", "", "fused loop, Eigen<4> EKF", msps(s, c.best("eigen")),
                    c.best("eigen") / c.best("graph"), none, ""});
    rows.push_back({"  covariance recomputed at every sample", msps(s, c.best("graph, recomputed")),
                    "fused loop, scalar-sparse EKF", msps(s, c.best("scalar")),
                    c.best("scalar") / c.best("graph, recomputed"), none,
                    "reuse_converged_covariance = false: as the loop does"});
    rows.push_back({"  hand lp, tc + the library's filter, recomputed", msps(s, c.best("library")),
                    "fused loop, scalar-sparse EKF", msps(s, c.best("scalar")),
                    c.best("scalar") / c.best("library"), none, "no runtime, no block"});
    const double t_blocks = c.best("graph") - c.best("source");
    rows.push_back({"  the three blocks (graph - source->null)", msps(s, t_blocks),
                    "fused loop, scalar-sparse EKF", msps(s, c.best("scalar")),
                    c.best("scalar") / t_blocks, none, ""});
}

int run(const Options& o) {
    const auto started = Clock::now();
    rt::PluginRegistry registry;
    registry.load(o.plugins, false);
    for (const auto& f : registry.failed())
        std::fprintf(stderr, "plugin %s failed: %s\n", f.file.c_str(), f.reason.c_str());
    for (const char* type : {"kalman", "binary_source", "csv_source", "null", "stats"})
        if (!registry.find(type))
            throw std::runtime_error(std::string("block type '") + type + "' not found in " +
                                     o.plugins.string() + " (build the plugins, or --plugins)");
    const bool have_ekf = registry.find("pseudo_model_ekf") != nullptr;

    const std::size_t n = o.samples;
    const auto nn = static_cast<std::uint64_t>(n);
    const std::size_t chunk = rt::default_chunk_size;
    const int reps = o.reps, slow_reps = std::min(o.reps, 3);
    const double rate = 1024.0, dt = 1.0 / rate;

    std::printf("sensorflow_bench_estimators: estimator blocks vs hand-written fixed-size Eigen "
                "filters, thread CPU time, best of %d, interleaved\n",
                reps);
    std::printf("plugins: %s\nsamples per measurement: %zu; chunk %zu (the runtime's default)\n",
                o.plugins.c_str(), n, chunk);
    std::printf("load average at start: %s (%ld CPUs)\n", load_average().c_str(),
                ::sysconf(_SC_NPROCESSORS_ONLN));

    TempFiles temp;
    if (o.chain_only) {
        std::vector<Row> rows;
        paper_chain_rows(registry, temp, n, reps, rows);
        print_table(rows);
        return 0;
    }
    const est::Model m3 = parse_model(model_3), m6 = parse_model(model_6);
    const LinearModel<3> lm3 = matrices<3>(m3, dt);
    const LinearModel<6> lm6 = matrices<6>(m6, dt);

    std::vector<double> uniform_times(n);
    for (std::size_t i = 0; i < n; ++i) uniform_times[i] = static_cast<double>(i) / rate;
    const std::vector<double> z3 = data_3(uniform_times, 3), z6 = data_6(n, rate, 6);
    const fs::path f3 = temp.path("z3.f64"), f6 = temp.path("z6.f64");
    write_binary(f3, z3);
    write_binary(f6, z6);

    // Verification: each graph once into `stats` against the hand-written filter.
    auto verify_kalman = [&](const char* what, const fs::path& data, const char* model,
                             auto&& reference) {
        Stats ref;
        reference(ref);
        const auto run = run_graph(
            registry,
            temp.write("verify.toml", kalman_graph(binary_source(data, rate), model, "stats")));
        const double d = stats_difference(what, run.result, ref);
        if (!(d < 1e-8))
            throw std::runtime_error(std::string(what) +
                                     ": the kalman block and the hand-written filter disagree "
                                     "(relative difference " +
                                     std::to_string(d) + ")");
        return std::pair{d, ref.last};
    };
    const auto [d3, last3] = verify_kalman("3 states", f3, model_3,
                                           [&](Stats& s) { hand_kalman<3>(lm3, z3, chunk, s); });
    const double d6 = verify_kalman("6 states", f6, model_6, [&](Stats& s) {
                          hand_kalman<6>(lm6, z6, chunk, s);
                      }).first;
    for (bool block_outputs : {false, true}) {
        Stats a, b;
        library_kalman(m3, dt, z3, chunk, block_outputs, a);
        hand_kalman<3>(lm3, z3, chunk, b);
        if (!(relative_difference(a.mean(), b.mean()) < 1e-8))
            throw std::runtime_error("the library's filter and the hand-written one disagree");
    }
    std::printf("verified: kalman block = hand-written filter (mean, min, max within %.1e for 3 "
                "states, %.1e for 6)\n",
                d3, d6);

    std::vector<Row> rows;

    // 1. kalman through the runtime vs the hand-written filter.
    auto linear_group = [&]<int N>(const std::string& label, const fs::path& data,
                                   const char* model, const est::Model& parsed,
                                   const LinearModel<N>& lm, const std::vector<double>& z) {
        const fs::path graph = temp.write("kalman" + std::to_string(N) + ".toml",
                                          kalman_graph(binary_source(data, rate), model, "null"));
        const fs::path source = temp.write("source" + std::to_string(N) + ".toml",
                                           source_graph(binary_source(data, rate)));
        Contest c;
        c.add_graph("graph", registry, graph, nn);
        c.add_graph("source", registry, source, nn);
        c.add_loop("hand", [&] {
            Discard d;
            hand_kalman<N>(lm, z, chunk, d);
        });
        c.add_loop("library_block", [&] {
            Discard d;
            library_kalman(parsed, dt, z, chunk, true, d);
        });
        c.run(reps);
        const double s = static_cast<double>(n);
        const double t_block = c.best("graph") - c.best("source");
        const std::string hand = "hand-written Eigen<" + std::to_string(N) + ">";
        rows.push_back({"kalman, " + label + ": graph", msps(s, c.best("graph")), hand,
                        msps(s, c.best("hand")), c.best("hand") / c.best("graph"), 1.0,
                        "binary_source -> kalman -> null"});
        rows.push_back({"  kalman block alone (graph - source->null)", msps(s, t_block), hand,
                        msps(s, c.best("hand")), c.best("hand") / t_block, 1.0, ""});
        rows.push_back({"  library Filter::run, the block's outputs",
                        msps(s, c.best("library_block")), hand, msps(s, c.best("hand")),
                        c.best("hand") / c.best("library_block"), none, "no runtime, no block"});
        return s / c.best("graph");
    };
    const double kalman3_rate = linear_group("3 states", f3, model_3, m3, lm3, z3);
    linear_group("6 states", f6, model_6, m6, lm6, z6);

    // 2. Irregular timestamps vs uniform, the same file read both ways.
    {
        const std::vector<double> times = tick_times(n, 7);
        const std::vector<double> zi = data_3(times, 8);
        const fs::path ticks_csv = temp.path("ticks.csv");
        char cell[64];
        write_csv(ticks_csv, zi, [&](std::string& out, std::size_t i) {
            const auto r = std::to_chars(cell, cell + sizeof cell, times[i]); // exact, shortest
            out.append(cell, r.ptr);
        });
        const std::vector<std::int64_t> us = decimal_micros(n, 9);
        const fs::path decimal_csv = temp.path("decimal.csv");
        write_csv(decimal_csv, zi, [&](std::string& out, std::size_t i) {
            char text[32];
            std::snprintf(text, sizeof text, "%lld.%06lld",
                          static_cast<long long>(us[i] / 1'000'000),
                          static_cast<long long>(us[i] % 1'000'000));
            out += text;
        });
        // The uniform reading's rate is the irregular one's nominal rate (the median period,
        // 4 ticks), so both start from the same discretization.
        const fs::path g_irregular = temp.write(
            "irregular.toml", kalman_graph(csv_source(ticks_csv, true, rate), model_3, "null"));
        const fs::path g_uniform = temp.write(
            "uniform.toml", kalman_graph(csv_source(ticks_csv, false, rate), model_3, "null"));
        const fs::path g_decimal = temp.write(
            "decimal.toml", kalman_graph(csv_source(decimal_csv, true, rate), model_3, "null"));
        const fs::path s_irregular =
            temp.write("irregular_source.toml", source_graph(csv_source(ticks_csv, true, rate)));
        const fs::path s_uniform =
            temp.write("uniform_source.toml", source_graph(csv_source(ticks_csv, false, rate)));

        auto discretizations = [&](const fs::path& g) {
            const auto run = run_graph(registry, g);
            return find_figure(run.result, "kf", "discretizations").value_or(-1.0);
        };
        const double disc_irregular = discretizations(g_irregular);
        const double disc_uniform = discretizations(g_uniform);
        const double disc_decimal = discretizations(g_decimal);
        std::printf("irregular stream: 1/4096 s ticks, periods of 3, 4, 5 ticks, 0.5%% lost (8 "
                    "ticks); kalman discretized %.0f times (uniform reading: %.0f); decimal-time "
                    "stream: %.0f times\n",
                    disc_irregular, disc_uniform, disc_decimal);

        Contest c;
        c.add_graph("irregular", registry, g_irregular, nn);
        c.add_graph("uniform", registry, g_uniform, nn);
        c.add_graph("irregular_source", registry, s_irregular, nn);
        c.add_graph("uniform_source", registry, s_uniform, nn);
        c.add_graph("decimal", registry, g_decimal, nn, slow_reps);
        c.run(reps);
        const double s = static_cast<double>(n);
        const double t_irr = c.best("irregular") - c.best("irregular_source");
        const double t_uni = c.best("uniform") - c.best("uniform_source");
        rows.push_back({"kalman, 3 states, irregular time: graph", msps(s, c.best("irregular")),
                        "the same, uniform stream", msps(s, c.best("uniform")),
                        c.best("uniform") / c.best("irregular"), 0.7,
                        "csv_source -> kalman -> null"});
        rows.push_back({"  kalman block alone (graph - source->null)", msps(s, t_irr),
                        "the same, uniform stream", msps(s, t_uni), t_uni / t_irr, 0.7, ""});
        char note[96];
        std::snprintf(note, sizeof note, "%.0f discretizations, best of %d", disc_decimal,
                      slow_reps);
        rows.push_back({"  decimal times (us, 6 decimals): graph", msps(s, c.best("decimal")),
                        "the same, uniform stream", msps(s, c.best("uniform")),
                        c.best("uniform") / c.best("decimal"), none, note});
    }

    // 3. statsmodels on the 3-state model and data.
    if (o.python.empty()) {
        rows.push_back(
            {"kalman / statsmodels", "", "statsmodels", "", none, none, "skipped (--no-python)"});
    } else {
        const fs::path model_file = temp.path("model3.txt");
        write_model_text(model_file, lm3);
        const std::string command = o.python.string() + " " + o.script.string() + " --samples " +
                                    std::to_string(n) + " --reps " + std::to_string(slow_reps) +
                                    " --model " + model_file.string() + " --data " + f3.string();
        std::string why;
        const auto values = run_script(command, why);
        if (values.empty()) {
            rows.push_back(
                {"kalman / statsmodels", "", "statsmodels", "", none, none, "skipped: " + why});
        } else {
            auto number = [&](const char* key) { return std::stod(values.at(key)); };
            const double check = number("check_exact");
            const double agreement = relative_difference(check, last3);
            const double converged = number("statsmodels_converged_at");
            const std::string version =
                values.count("statsmodels_version") ? values.at("statsmodels_version") : "?";
            auto row = [&](std::string what, std::string against, double per_s, std::string note) {
                char text[32];
                std::snprintf(text, sizeof text, "%.2f", per_s * 1e-6);
                rows.push_back({std::move(what), "", std::move(against), text, kalman3_rate / per_s,
                                none, std::move(note)});
            };
            char note[160];
            std::snprintf(note, sizeof note,
                          "statsmodels %s, best of 1; P converged at sample %.0f", version.c_str(),
                          converged);
            row("kalman, 3 states, graph / statsmodels", "ssm.filter(), default",
                number("statsmodels_samples_per_s"), note);
            rows.back().rate = msps(static_cast<double>(n), static_cast<double>(n) / kalman3_rate);
            row("  the same", "  filtered mean only", number("statsmodels_conserve_samples_per_s"),
                "conserve_memory: no covariances stored");
            std::snprintf(note, sizeof note,
                          "and tolerance = 0 (no steady state); last signal = hand's to %.1e",
                          agreement);
            row("  the same", "  filtered mean only, exact",
                number("statsmodels_exact_samples_per_s"), note);
            if (!(agreement < 1e-9))
                std::printf("warning: statsmodels' last filtered signal %.17g differs from the "
                            "hand-written filter's %.17g\n",
                            check, last3);
        }
    }

    // 4. The pseudo-model EKF, when the build has it.
    if (!have_ekf) {
        rows.push_back({"pseudo_model_ekf / hand EKF", "", "", "", none, 1.5,
                        "skipped: block type not in the plugins"});
    } else {
        const est::Model offset = parse_model(model_fig4);
        const EkfModel em =
            ekf_model(offset, 0.01, 1.0, 1e-3, 1e-4, offset.default_initial_variance());
        const std::vector<double> ze = data_fig4(n, 4);
        const fs::path fe = temp.path("fig4.f64");
        write_binary(fe, ze);
        const double ekf_rate = 100.0;
        Stats ref;
        hand_ekf(em, ze, chunk, ref);
        const auto check = run_graph(
            registry, temp.write("verify.toml", ekf_graph(binary_source(fe, ekf_rate), "stats")));
        const double d = stats_difference("pseudo_model_ekf", check.result, ref);
        std::printf("pseudo_model_ekf vs the hand-written EKF: mean, min, max within %.1e%s\n", d,
                    d < 1e-6 ? "" : " (they DISAGREE)");

        const fs::path graph =
            temp.write("ekf.toml", ekf_graph(binary_source(fe, ekf_rate), "null"));
        const fs::path source =
            temp.write("ekf_source.toml", source_graph(binary_source(fe, ekf_rate)));
        Contest c;
        c.add_graph("graph", registry, graph, nn);
        c.add_graph("source", registry, source, nn);
        c.add_loop("hand", [&] {
            Discard dd;
            hand_ekf(em, ze, chunk, dd);
        });
        c.run(reps);
        const double s = static_cast<double>(n);
        const double t_block = c.best("graph") - c.best("source");
        rows.push_back({"pseudo_model_ekf, fig. 4 model: graph", msps(s, c.best("graph")),
                        "hand-written Eigen<4> EKF", msps(s, c.best("hand")),
                        c.best("hand") / c.best("graph"), 1.5,
                        "binary_source -> pseudo_model_ekf -> null"});
        rows.push_back({"  pseudo_model_ekf alone (graph - source->null)", msps(s, t_block),
                        "hand-written Eigen<4> EKF", msps(s, c.best("hand")),
                        c.best("hand") / t_block, 1.5, ""});
    }

    // 5. The paper's chain, when the build has its blocks.
    if (have_ekf && registry.find("butterworth") && registry.find("temperature_correction"))
        paper_chain_rows(registry, temp, n, reps, rows);

    std::printf("\nratio = reference time / measured time (> 1: faster than the reference); "
                "M/s = million samples per second\n");
    print_table(rows);
    std::printf("load average at end: %s; total time %.1f s\n", load_average().c_str(),
                seconds_since(started));
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    try {
        return run(parse(argc, argv));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sensorflow_bench_estimators: %s\n", e.what());
        return 1;
    }
}
