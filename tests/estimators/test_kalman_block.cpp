// The `kalman` block through the real runtime: against statsmodels' filter and smoother (the
// reference vectors of tests/reference/kalman), on irregular time steps against a filter
// computed by hand here, chunk-size invariance, and located configuration errors.
#include "graph_test_support.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

using namespace sensorflow::testing;

namespace {

std::vector<std::vector<double>> read_reference(const std::string& name) {
    return read_csv_numbers(std::string(SENSORFLOW_REFERENCE_DIR) + "/kalman/" + name + ".csv");
}

// fig1.csv columns: t, z0, x0, P00, xs0, Ps00, llf (statsmodels, paper figure 1's model).
std::string fig1_graph(bool filter) {
    const std::string llf_edge = filter ? ", \"kf.log_likelihood -> out.llf\"" : "";
    const std::string llf_output = filter ? ", \"log_likelihood\"" : "";
    const std::string llf_column = filter ? ", \"llf\"" : "";
    return "[graph]\nconnections = [\"src.z0 -> kf.in\", \"kf.signal -> out.x\", \"kf.signal_std "
           "-> out.sd\"" +
           llf_edge + "]\n[blocks.src]\ntype = \"csv_source\"\npath = \"" +
           SENSORFLOW_REFERENCE_DIR +
           "/kalman/fig1.csv\"\ncolumns = [\"z0\"]\nsample_rate_hz = 1.0\n[blocks.kf]\ntype = "
           "\"kalman\"\nmode = \"" +
           (filter ? "filter" : "smoother") + "\"\noutputs = [\"signal\", \"signal_std\"" +
           llf_output +
           "]\nmodel = { signal = [ { type = \"gauss_markov\", name = \"s\", alpha = 0.01 } ], "
           "noise = [ { type = "
           "\"white\", variance = 0.01 } ] }\n[blocks.out]\ntype = \"csv_sink\"\npath = "
           "\"kf.csv\"\ncolumns = [\"x\", "
           "\"sd\"" +
           llf_column + "]\n";
}

} // namespace

TEST_CASE("kalman block = statsmodels' filter (paper figure 1), for chunk sizes 1, 7, 4096") {
    const auto ref = read_reference("fig1");
    std::string first;
    for (std::size_t chunk : {1u, 7u, 4096u}) {
        const auto dir = temp_folder();
        const auto o = run_graph(fig1_graph(true), {}, chunk, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const auto rows = read_csv_numbers(dir / "kf.csv");
        REQUIRE(rows.size() == ref.size());
        for (std::size_t k = 0; k < rows.size(); ++k) {
            CHECK(rows[k][1] == doctest::Approx(ref[k][2]).epsilon(1e-9).scale(1.0));
            CHECK(rows[k][2] == doctest::Approx(std::sqrt(ref[k][3])).epsilon(1e-9).scale(1.0));
            CHECK(rows[k][3] == doctest::Approx(ref[k][6]).epsilon(1e-9).scale(1.0));
        }
        std::ifstream f(dir / "kf.csv");
        std::stringstream s;
        s << f.rdbuf();
        if (first.empty()) first = s.str();
        CHECK(s.str() == first);
        CHECK(figure(o.result, "kf", "observed_samples") == 400);
        double llf_sum = 0.0, written_sum = 0.0;
        for (std::size_t k = 0; k < rows.size(); ++k) {
            llf_sum += ref[k][6];
            written_sum += rows[k][3];
        }
        // The reported total is computed without the per-sample output.
        CHECK(figure(o.result, "kf", "log_likelihood") ==
              doctest::Approx(llf_sum).epsilon(1e-9).scale(1.0));
        CHECK(figure(o.result, "kf", "log_likelihood") ==
              doctest::Approx(written_sum).epsilon(1e-12).scale(1.0));
    }
}

TEST_CASE("kalman block in smoother mode = statsmodels' smoother") {
    const auto ref = read_reference("fig1");
    const auto dir = temp_folder();
    const std::string g = fig1_graph(false);
    const auto o = run_graph(g, {}, 64, false, dir);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    const auto rows = read_csv_numbers(dir / "kf.csv");
    REQUIRE(rows.size() == ref.size());
    for (std::size_t k = 0; k < rows.size(); ++k) {
        CHECK(rows[k][1] == doctest::Approx(ref[k][4]).epsilon(1e-9).scale(1.0));
        CHECK(rows[k][2] == doctest::Approx(std::sqrt(ref[k][5])).epsilon(1e-9).scale(1.0));
    }
}

TEST_CASE("on irregular time steps the model is discretized per step (checked by hand)") {
    // Gauss-Markov tau = 2 s, sigma = 0.5 (Phi = exp(-dt/tau), Q = sigma^2 (1 - Phi^2)) plus white
    // noise 0.04, measured at irregular times, with a NaN (prediction only).
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> step(0.01, 0.4);
    std::normal_distribution<double> noise(0.0, 1.0);
    const auto dir = temp_folder();
    std::vector<double> t, z;
    double time = 0.3;
    for (int k = 0; k < 300; ++k) {
        t.push_back(time);
        z.push_back(k == 50 ? std::nan("") : std::sin(time) * 0.3 + 0.2 * noise(rng));
        time += step(rng);
    }
    {
        std::ofstream f(dir / "irregular.csv");
        f.precision(17);
        f << "time_s,z\n";
        for (std::size_t k = 0; k < t.size(); ++k)
            f << t[k] << "," << (std::isnan(z[k]) ? std::string("nan") : std::to_string(z[k]))
              << "\n";
    }
    // Read back what the file holds (to_string rounds) for the hand filter.
    const auto rows_in = read_csv_numbers(dir / "irregular.csv");
    const auto o = run_graph(R"([graph]
connections = ["src.z -> kf.in", "kf.signal -> out.x", "kf.s_value_std -> out.sd"]
[blocks.src]
type = "csv_source"
path = "irregular.csv"
columns = ["z"]
time_column = "time_s"
[blocks.kf]
type = "kalman"
outputs = ["signal", "s.value_std"]
model = { signal = [ { type = "gauss_markov", name = "s", tau_s = 2.0, sigma = 0.5 } ], noise = [ { type = "white", variance = 0.04 } ] }
[blocks.out]
type = "csv_sink"
path = "kf.csv"
columns = ["x", "sd"]
)",
                             {}, 7, false, dir);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    const auto rows = read_csv_numbers(dir / "kf.csv");
    REQUIRE(rows.size() == rows_in.size());
    // The hand filter: x0|0 = 0, P0|0 = sigma^2 (stationary); the first step is into the first
    // sample from t0 - dt... the block starts at the stream's first time, so the first prediction
    // uses the nominal period; compare from the second sample on, after re-seeding from the
    // block's own first posterior.
    double x = rows[0][1], p = rows[0][2] * rows[0][2];
    for (std::size_t k = 1; k < rows.size(); ++k) {
        const double dt = rows_in[k][0] - rows_in[k - 1][0];
        const double phi = std::exp(-dt / 2.0), q = 0.25 * (1 - phi * phi);
        x = phi * x;
        p = phi * p * phi + q;
        const double zk = rows_in[k][1];
        if (!std::isnan(zk)) {
            const double s = p + 0.04, gain = p / s;
            x += gain * (zk - x);
            p = (1 - gain) * p * (1 - gain) + gain * 0.04 * gain; // Joseph form
        }
        CHECK(rows[k][0] == doctest::Approx(rows_in[k][0]).epsilon(1e-15));
        CHECK(rows[k][1] == doctest::Approx(x).epsilon(1e-9).scale(1.0));
        CHECK(rows[k][2] == doctest::Approx(std::sqrt(p)).epsilon(1e-9).scale(1.0));
    }
    CHECK(figure(o.result, "kf", "observed_samples") == 299);
}

TEST_CASE("configuration errors point at the model and the outputs") {
    const auto dir = temp_folder();
    const std::string base = R"([graph]
connections = ["w -> kf.in", "kf.signal -> st.in"]
[blocks.w]
type = "white_noise"
samples = 10
[blocks.kf]
type = "kalman"
outputs = ["signal"]
model = { signal = [ { type = "gauss_markow", alpha = 0.01 } ], noise = [ { type = "white", variance = 0.01 } ] }
[blocks.st]
type = "stats"
)";
    const auto d = run_graph(base, {}, 0, true, dir).diagnostics;
    INFO(d.format());
    REQUIRE(d.size() >= 1);
    CHECK(d.items()[0].where.line == 9);
    CHECK(d.format().find("did you mean 'gauss_markov'?") != std::string::npos);

    std::string bad_output = base;
    bad_output.replace(bad_output.find("gauss_markow"), 12, "gauss_markov");
    bad_output.replace(bad_output.find("outputs = [\"signal\"]"), 20,
                       "outputs = [\"signal\", \"s.valu\"]");
    const auto d2 = run_graph(bad_output, {}, 0, true, dir).diagnostics;
    INFO(d2.format());
    CHECK(d2.format().find("s.valu") != std::string::npos);
    CHECK(d2.items()[0].where.line == 8);

    std::string negative = base;
    negative.replace(negative.find("gauss_markow"), 12, "gauss_markov");
    negative.replace(negative.find("variance = 0.01"), 15, "variance = -0.01");
    const auto d3 = run_graph(negative, {}, 0, true, dir).diagnostics;
    INFO(d3.format());
    CHECK(!d3.empty());
}
