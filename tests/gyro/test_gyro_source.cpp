// The gyro source: each error term's statistics against its continuous model (tolerances of
// several standard errors of the estimate, given beside each check), the deterministic formulas
// to rounding, quantization, the scenarios, and bit-identical output for any chunk size.
#include "gyro_test_support.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <set>

using namespace sensorflow::testing;

namespace {

constexpr double lsb16 = 500.0 / 65536.0;

// At rest, with every error term off but those `params` sets.
std::string only(const std::string& params, const std::vector<std::string>& keep = {}) {
    return with_terms_off("scenario = \"static\"\n" + params, keep);
}

double true_warmup(double t) {
    return 25.0 + 12.0 * (1.0 - std::exp(-t / 600.0));
}
double thermal_formula(double temperature) {
    const double d = temperature - 25.0;
    return 0.5 + 0.01 * d + 5e-4 * d * d;
}
double scale_formula(double temperature) {
    return 1.005 * (1.0 + 1e-4 * (temperature - 25.0));
}

} // namespace

TEST_CASE("gyro: white rate noise has per-sample std N sqrt(fs)") {
    // Default density 0.005 deg/s/sqrt(Hz) at 100 Hz: sigma = 0.05 deg/s. With n = 100000 the
    // sample std has a relative standard error 1/sqrt(2n) = 0.22%: 1% is 4.5 of them. The mean's
    // standard error is sigma/sqrt(n) = 1.6e-4, the lag-1 correlation's 1/sqrt(n) = 0.0032.
    {
        const auto c = simulate_gyro(only("samples = 100000", {"arw_dps_per_sqrt_hz"}), {"rate"});
        const auto& x = c.at("rate");
        CHECK(std::sqrt(variance(x)) == rel(0.05).epsilon(0.01));
        CHECK(std::abs(mean(x)) < 4 * 0.05 / std::sqrt(1e5));
        CHECK(std::abs(lag1_correlation(x)) < 4 / std::sqrt(1e5));
    }
    // The density scales with sqrt(fs), not fs: 0.01 at 400 Hz is 0.2 per sample (n = 40000,
    // standard error 0.35%, tolerance 2%).
    {
        const auto c = simulate_gyro(
            only("samples = 40000\nsample_rate_hz = 400.0\narw_dps_per_sqrt_hz = 0.01"), {"rate"});
        CHECK(std::sqrt(variance(c.at("rate"))) == rel(0.2).epsilon(0.02));
    }
}

TEST_CASE("gyro: Gauss-Markov bias variance and correlation") {
    // tau = 1 s, sigma = 0.5 at 100 Hz over 2000 s. For an AR(1) with phi near 1 the sample
    // variance has relative standard error sqrt(2 tau / T) = 3.2% (tolerance 15%), the lag-1
    // correlation sqrt((1 - phi^2) / n) = 3.2e-4 (tolerance 1.5e-3).
    const auto c = simulate_gyro(only("samples = 200000\ngm_sigma_dps = 0.5\ngm_tau_s = 1.0"),
                                 {"bias_gm", "rate"});
    const auto& b = c.at("bias_gm");
    CHECK(variance(b) == rel(0.25).epsilon(0.15));
    CHECK(lag1_correlation(b) == rel(std::exp(-0.01)).epsilon(0.0015));
    // With every other term off, the measurement is the bias itself.
    CHECK(c.at("rate") == b);
}

TEST_CASE("gyro: rate random walk increments have variance K^2 dt") {
    // K = 1e-4 deg/s/sqrt(s) (the default) at 100 Hz: 1e-10 (deg/s)^2 per step. n = 100000
    // increments: relative standard error sqrt(2/n) = 0.45%, tolerance 2%.
    const auto c = simulate_gyro(only("samples = 100001\nrrw_dps_per_sqrt_s = 1e-4"), {"rate_rw"});
    const auto& x = c.at("rate_rw");
    CHECK(x.front() == 0.0);
    const auto d = differences(x);
    CHECK(variance(d) == rel(1e-10).epsilon(0.02));
    CHECK(std::abs(lag1_correlation(d)) < 4 / std::sqrt(1e5));
}

TEST_CASE("gyro: integrated random walk is exactly discretized") {
    // Sampling x'' = w (density q) exactly, the second difference x_{k+1} - 2 x_k + x_{k-1} is
    // the integral of w against a triangle of width 2 dt: variance (2/3) q dt^3 and lag-1
    // correlation 1/4. An Euler scheme gives q dt^3 and 0 instead. n = 100000: standard errors
    // 0.5% and 0.003; tolerances 2.5% and 0.015.
    const double q = 1e-2, dt = 0.01;
    const auto c = simulate_gyro(only("samples = 100002\nirw_q = 1e-2"), {"drift_irw"});
    const auto& x = c.at("drift_irw");
    CHECK(x.front() == 0.0);
    const auto d2 = differences(differences(x));
    CHECK(variance(d2) == rel(2.0 / 3.0 * q * dt * dt * dt).epsilon(0.025));
    CHECK(lag1_correlation(d2) == rel(0.25).epsilon(0.06));
}

TEST_CASE("gyro: spread over seeds of the drift, the random walk and the bias start") {
    // 1000 gyros of seeds 1..1000 in one graph, sampled every 100 s for 2100 s: the
    // discretizations are exact, so even so coarse a step must give the continuous models'
    // spread. Over seeds, drift_irw at 2100 s has std 0.05 deg/s (the default q's definition),
    // rate_rw K sqrt(T) = 4.58e-3 deg/s, and bias_gm starts from its stationary std 0.002. A std
    // over 1000 draws has relative standard error 1/sqrt(2000) = 2.2%: tolerance 10%.
    const int seeds = 1000;
    std::string blocks, connections, columns;
    for (int s = 1; s <= seeds; ++s) {
        const std::string g = "g" + std::to_string(s), id = std::to_string(s);
        blocks.append("[blocks.").append(g).append("]\ntype = \"gyro\"\nscenario = \"static\"\n");
        blocks.append("sample_rate_hz = 0.01\nsamples = 22\nseed = ").append(id).append("\n");
        for (const char* port : {"drift_irw", "rate_rw", "bias_gm"}) {
            connections.append(connections.empty() ? "\"" : ", \"");
            connections.append(g).append(".").append(port).append(" -> out.");
            connections.append(port).append(id).append("\"");
            columns.append(columns.empty() ? "\"" : ", \"").append(port).append(id).append("\"");
        }
    }
    const auto dir = temp_folder();
    std::string graph = "[graph]\nconnections = [";
    graph.append(connections).append("]\n").append(blocks);
    graph.append(
        "[blocks.out]\ntype = \"csv_sink\"\npath = \"out.csv\"\ntime = false\ncolumns = [");
    graph.append(columns).append("]\n");
    const auto o = run_graph(graph, {}, 0, false, dir);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    const auto rows = read_csv_numbers(dir / "out.csv");
    REQUIRE(rows.size() == 22);
    std::vector<double> drift, walk, bias0;
    for (std::size_t s = 0; s < seeds; ++s) {
        drift.push_back(rows.back().at(3 * s));
        walk.push_back(rows.back().at(3 * s + 1));
        bias0.push_back(rows.front().at(3 * s + 2));
    }
    CHECK(std::sqrt(variance(drift)) == rel(0.05).epsilon(0.1));
    CHECK(std::sqrt(variance(walk)) == rel(1e-4 * std::sqrt(2100.0)).epsilon(0.1));
    CHECK(std::sqrt(variance(bias0)) == rel(0.002).epsilon(0.1));
    // Means: 4 standard errors (std / sqrt(1000)).
    CHECK(std::abs(mean(drift)) < 4 * 0.05 / std::sqrt(1000.0));
    CHECK(std::abs(mean(walk)) < 4 * 4.58e-3 / std::sqrt(1000.0));
    CHECK(std::abs(mean(bias0)) < 4 * 0.002 / std::sqrt(1000.0));
}

TEST_CASE("gyro: thermal bias and scale factor follow the noise-free temperature") {
    // Noise terms and quantization off: the measurement is k(T) true_rate + thermal_bias, both
    // from T = 25 + 12 (1 - exp(-t/600 s)); checked to rounding at every sample.
    const std::string off = "arw_dps_per_sqrt_hz = 0.0\ngm_sigma_dps = 0.0\nrrw_dps_per_sqrt_s = "
                            "0.0\nirw_q = 0.0\nadc_bits = 0\nfull_scale_dps = 0.0\n"
                            "sample_rate_hz = 10.0\n";
    const auto c = simulate_gyro(off + "temperature_noise_degc = 0.0", gyro_ports());
    const auto& temp = c.at("temperature");
    REQUIRE(temp.size() == 21000);
    std::size_t scale_checked = 0;
    for (std::size_t k = 0; k < temp.size(); ++k) {
        const double t = static_cast<double>(k) / 10.0;
        REQUIRE(temp[k] == rel(true_warmup(t)).epsilon(1e-13));
        REQUIRE(c.at("thermal_bias")[k] == rel(thermal_formula(temp[k])).epsilon(1e-13));
        REQUIRE(c.at("true_offset")[k] == c.at("thermal_bias")[k]);
        const double truth = c.at("true_rate")[k];
        REQUIRE(truth == (t < 1050.0 ? 0.0 : 100.0));
        if (truth != 0) {
            const double k_measured = (c.at("rate")[k] - c.at("true_offset")[k]) / truth;
            REQUIRE(k_measured == rel(scale_formula(temp[k])).epsilon(1e-12));
            ++scale_checked;
        }
    }
    CHECK(scale_checked == 10500);
    // The temperature output carries 0.05 degC of white noise (n = 21000: standard error 0.5%,
    // tolerance 3%), but the bias still follows the true temperature exactly.
    const auto noisy = simulate_gyro(off, {"temperature", "thermal_bias"});
    std::vector<double> temperature_noise;
    for (std::size_t k = 0; k < noisy.at("temperature").size(); ++k) {
        const double truth = true_warmup(static_cast<double>(k) / 10.0);
        temperature_noise.push_back(noisy.at("temperature")[k] - truth);
        REQUIRE(noisy.at("thermal_bias")[k] == rel(thermal_formula(truth)).epsilon(1e-13));
    }
    CHECK(std::sqrt(variance(temperature_noise)) == rel(0.05).epsilon(0.03));
}

TEST_CASE("gyro: true_offset is the sum of the components and all the measurement adds") {
    const auto all = simulate_gyro("duration_s = 300.0\nstep_time_s = 100.0", gyro_ports());
    for (std::size_t k = 0; k < all.at("rate").size(); ++k) {
        const double sum = all.at("bias_gm")[k] + all.at("rate_rw")[k] + all.at("drift_irw")[k] +
                           all.at("thermal_bias")[k];
        REQUIRE(all.at("true_offset")[k] == rel(sum).epsilon(1e-14));
    }
    // Without white noise and quantization: rate = k(T) true_rate + true_offset exactly.
    const auto c = simulate_gyro("duration_s = 300.0\nstep_time_s = 100.0\narw_dps_per_sqrt_hz = "
                                 "0.0\nadc_bits = 0\nfull_scale_dps = 0.0\n"
                                 "temperature_noise_degc = 0.0",
                                 gyro_ports());
    for (std::size_t k = 0; k < c.at("rate").size(); ++k) {
        const double expected =
            scale_formula(c.at("temperature")[k]) * c.at("true_rate")[k] + c.at("true_offset")[k];
        REQUIRE(c.at("rate")[k] == rel(expected).epsilon(1e-13));
    }
    CHECK(c.at("true_rate")[9999] == 0.0);
    CHECK(c.at("true_rate")[10000] == 100.0);
}

TEST_CASE("gyro: 16-bit quantization over +-250 deg/s, with saturation") {
    // Noise off, so that the rounding error rate - (k true_rate + offset) is visible: within half
    // a step of 500/65536, and spreading over most of it as the thermal bias drifts.
    const std::string off = "arw_dps_per_sqrt_hz = 0.0\ngm_sigma_dps = 0.0\nrrw_dps_per_sqrt_s = "
                            "0.0\nirw_q = 0.0\ntemperature_noise_degc = 0.0\nsample_rate_hz = "
                            "10.0\n";
    const auto c = simulate_gyro(off, gyro_ports());
    double largest = 0;
    std::set<double> levels;
    for (std::size_t k = 0; k < c.at("rate").size(); ++k) {
        const double r = c.at("rate")[k];
        const double code = r / lsb16;
        REQUIRE(std::abs(code - std::round(code)) < 1e-9);
        const double exact =
            scale_formula(c.at("temperature")[k]) * c.at("true_rate")[k] + c.at("true_offset")[k];
        const double error = r - exact;
        REQUIRE(std::abs(error) <= lsb16 / 2 + 1e-12);
        largest = std::max(largest, std::abs(error));
        levels.insert(r);
    }
    CHECK(largest > 0.45 * lsb16);
    double smallest_gap = 1e9;
    for (auto it = std::next(levels.begin()); it != levels.end(); ++it)
        smallest_gap = std::min(smallest_gap, *it - *std::prev(it));
    CHECK(smallest_gap == rel(lsb16).epsilon(1e-9));

    // Beyond full scale: the extreme codes, 32767 and -32768 steps.
    const auto up = simulate_gyro(off + "step_rate_dps = 400.0", {"rate", "true_rate"});
    CHECK(up.at("rate").back() == 32767 * lsb16);
    const auto down = simulate_gyro(off + "step_rate_dps = -400.0", {"rate"});
    CHECK(down.at("rate").back() == -250.0);
    // Other widths and ranges: 8 bits over +-100 deg/s round to the nearest step of 200/256.
    const auto coarse = simulate_gyro(off + "adc_bits = 8\nfull_scale_dps = 100.0\nstep_rate_dps "
                                            "= 37.3",
                                      gyro_ports());
    const double lsb8 = 200.0 / 256.0;
    for (std::size_t k = 0; k < coarse.at("rate").size(); ++k) {
        const double exact =
            scale_formula(coarse.at("temperature")[k]) * coarse.at("true_rate")[k] +
            coarse.at("true_offset")[k];
        REQUIRE(std::abs(coarse.at("rate")[k] - lsb8 * std::round(exact / lsb8)) < 1e-9);
    }
    // Saturation without quantization clips at exactly full scale and leaves the rest untouched.
    const auto clipped = simulate_gyro(
        off + "adc_bits = 0\nfull_scale_dps = 100.0\nstep_rate_dps = 150.0", gyro_ports());
    CHECK(clipped.at("rate").back() == 100.0);
    CHECK(clipped.at("rate").front() == clipped.at("true_offset").front());
}

TEST_CASE("gyro: scenarios") {
    // step (the default): 35 min at 100 Hz, 0 -> 100 deg/s at 1050 s.
    {
        const auto c = simulate_gyro("", {"true_rate", "rate"});
        const auto& truth = c.at("true_rate");
        REQUIRE(truth.size() == 210000);
        CHECK(truth[104999] == 0.0);
        CHECK(truth[105000] == 100.0);
        CHECK(truth.back() == 100.0);
        // At the end: 100 k(T) + thermal bias ~ 101.3 deg/s (T ~ 36.9 degC). White noise (0.05)
        // and drift (0.05 at 2100 s) add about 0.07 deg/s (1 sigma): 0.3 deg/s is 4 sigma.
        CHECK(c.at("rate").back() ==
              rel(100 * scale_formula(true_warmup(2100)) + thermal_formula(true_warmup(2100)))
                  .epsilon(0.003));
    }
    // static: 4 h at rest (checked at 1 Hz).
    {
        const auto c = simulate_gyro("scenario = \"static\"\nsample_rate_hz = 1.0",
                                     {"true_rate", "temperature"});
        REQUIRE(c.at("true_rate").size() == 14400);
        for (double r : c.at("true_rate")) REQUIRE(r == 0.0);
        CHECK(c.at("temperature").back() == rel(37.0).epsilon(0.01));
    }
    // thermal_ramp: 10 -> 50 -> 10 degC in two 1800 s ramps, at rest.
    {
        const auto c = simulate_gyro(
            "scenario = \"thermal_ramp\"\nsample_rate_hz = 1.0\ntemperature_noise_degc = 0.0",
            {"true_rate", "temperature", "thermal_bias"});
        const auto& temp = c.at("temperature");
        REQUIRE(temp.size() == 3600);
        for (std::size_t k = 0; k < temp.size(); ++k) {
            const double t = static_cast<double>(k);
            const double expected = t <= 1800 ? 10 + 40 * t / 1800 : 50 - 40 * (t - 1800) / 1800;
            REQUIRE(temp[k] == rel(expected).epsilon(1e-13));
            REQUIRE(c.at("true_rate")[k] == 0.0);
            REQUIRE(c.at("thermal_bias")[k] == rel(thermal_formula(expected)).epsilon(1e-13));
        }
        // ramp_s sets the length when the duration is not given.
        const auto shorter = simulate_gyro(
            "scenario = \"thermal_ramp\"\nsample_rate_hz = 1.0\nramp_s = 100.0", {"temperature"});
        CHECK(shorter.at("temperature").size() == 200);
    }
}

TEST_CASE("gyro: reproducible, chunk-size independent, terms drawn independently") {
    const std::string params = "duration_s = 30.0\nstep_time_s = 10.0";
    const auto a = simulate_gyro(params, gyro_ports(), 4096);
    CHECK(a == simulate_gyro(params, gyro_ports(), 7));
    CHECK(a == simulate_gyro(params, gyro_ports(), 1));
    CHECK(a == simulate_gyro(params, gyro_ports(), 4096));
    const auto other_seed = simulate_gyro(params + "\nseed = 2", gyro_ports());
    for (const char* port : {"rate", "temperature", "bias_gm", "rate_rw", "drift_irw"}) {
        CAPTURE(port);
        CHECK(a.at(port) != other_seed.at(port));
    }
    // Switching the Gauss-Markov bias off changes neither the other terms nor the white noise.
    const auto no_gm = simulate_gyro(params + "\ngm_sigma_dps = 0.0", gyro_ports());
    CHECK(no_gm.at("rate_rw") == a.at("rate_rw"));
    CHECK(no_gm.at("drift_irw") == a.at("drift_irw"));
    CHECK(no_gm.at("temperature") == a.at("temperature"));
    for (double b : no_gm.at("bias_gm")) REQUIRE(b == 0.0);
}
