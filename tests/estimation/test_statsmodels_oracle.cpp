// The linear filter and the RTS smoother against statsmodels' state-space implementation
// (scripts/reference/kalman_statsmodels.py wrote the vectors). The models are stated here in the
// model-file syntax, so these tests also check the component formulas against the script's own.
// Tolerance: 1e-9, relative to max(1, |reference|), for states, covariances and llf_obs.
#include "reference_csv.hpp"
#include "toml_value.hpp"

#include <sensorflow/estimation/kalman_filter.hpp>
#include <sensorflow/estimation/model_toml.hpp>
#include <sensorflow/estimation/rts_smoother.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>

using namespace sensorflow;
using namespace sensorflow::estimation;

namespace {

constexpr double tolerance = 1e-9;

bool close(double value, double reference) {
    return std::abs(value - reference) <= tolerance * std::max(1.0, std::abs(reference));
}

struct OracleCase {
    const char* file;
    double dt;
    const char* model_toml;
};

struct Column {
    std::string name;
    std::size_t index;
};

void check_case(const OracleCase& c) {
    INFO("case " << std::string(c.file));
    const test::ReferenceTable ref =
        test::read_reference_csv(std::string("kalman/") + c.file + ".csv");
    const Model model = model_from_value(test::parse_toml(c.model_toml));
    const std::size_t n = model.state_size(), m = model.measurement_size(), count = ref.rows.size();

    std::vector<double> z(count * m);
    for (std::size_t k = 0; k < count; ++k)
        for (std::size_t i = 0; i < m; ++i) z[k * m + i] = ref.at(k, "z" + std::to_string(i));

    std::vector<double> x(count * n), p(count * n * n), llf(count);
    auto filter = make_filter(model, {.dt = c.dt, .t0 = ref.at(0, "t")});
    filter->run(z, {.state = x, .covariance = p, .log_likelihood = llf});

    // Block size 64 forces the backward pass across several blocks.
    RtsSmoother smoother(model, {.dt = c.dt, .t0 = ref.at(0, "t")}, {.block_samples = 64});
    smoother.push(z);
    smoother.smooth();
    std::vector<double> xs(count * n), ps(count * n * n);
    smoother.read(0, xs, ps);

    std::size_t mismatches = 0;
    auto expect = [&](double value, double reference, const std::string& what, std::size_t k) {
        if (close(value, reference)) return;
        if (++mismatches <= 10)
            MESSAGE(what << " at sample " << k << ": " << std::setprecision(17) << value
                         << " vs statsmodels " << reference);
    };
    for (std::size_t k = 0; k < count; ++k) {
        expect(llf[k], ref.at(k, "llf"), "llf", k);
        for (std::size_t i = 0; i < n; ++i) {
            expect(x[k * n + i], ref.at(k, "x" + std::to_string(i)), "x" + std::to_string(i), k);
            expect(xs[k * n + i], ref.at(k, "xs" + std::to_string(i)), "xs" + std::to_string(i), k);
            for (std::size_t j = i; j < n; ++j) {
                const std::string ij = std::to_string(i) + std::to_string(j);
                expect(p[k * n * n + i * n + j], ref.at(k, "P" + ij), "P" + ij, k);
                expect(p[k * n * n + j * n + i], ref.at(k, "P" + ij), "P" + ij + " (lower)", k);
                expect(ps[k * n * n + i * n + j], ref.at(k, "Ps" + ij), "Ps" + ij, k);
            }
        }
    }
    CHECK(mismatches == 0);

    // The totals come without any per-sample output (no logarithm per sample), chunk by chunk.
    double llf_sum = 0.0;
    std::size_t observed = 0;
    for (std::size_t k = 0; k < count; ++k) {
        llf_sum += ref.at(k, "llf");
        bool seen = false;
        for (std::size_t i = 0; i < m; ++i) seen = seen || !std::isnan(z[k * m + i]);
        observed += seen ? 1 : 0;
    }
    auto quiet = make_filter(model, {.dt = c.dt, .t0 = ref.at(0, "t")});
    for (std::size_t first = 0; first < count; first += 37)
        quiet->run(std::span<const double>(z).subspan(
            first * m, std::min<std::size_t>(37, count - first) * m));
    const FilterTotals totals = quiet->totals();
    CHECK(totals.observed_samples == observed);
    CHECK(close(totals.log_likelihood, llf_sum));
    CHECK(close(filter->totals().log_likelihood, llf_sum));
    CHECK((quiet->state() - filter->state()).cwiseAbs().maxCoeff() == 0.0);
    quiet->reset();
    CHECK(quiet->totals().observed_samples == 0);
    CHECK(quiet->totals().log_likelihood == 0.0);
}

} // namespace

TEST_CASE("statsmodels oracle: paper figure 1 (Gauss-Markov alpha = 0.01 + white 0.01)") {
    check_case({"fig1", 1.0, R"(
        signal = [ { type = "gauss_markov", name = "s", alpha = 0.01 } ]
        noise = [ { type = "white", variance = 0.01 } ]
    )"});
}

TEST_CASE(
    "statsmodels oracle: paper figure 2 (ramp with wrong initial slope + Gauss-Markov + white)") {
    check_case({"fig2", 0.1, R"(
        signal = [ { type = "ramp", name = "ramp", per_sample = true, initial = [0.0, 10.0], initial_variance = 100.0 } ]
        noise = [ { type = "gauss_markov", name = "gm", tau_s = 20.0, sigma = 0.05 },
                  { type = "white", variance = 0.1 } ]
    )"});
}

TEST_CASE("statsmodels oracle: two sines with random-walk amplitudes (time-varying H)") {
    check_case({"two_sines", 0.05, R"(
        signal = [ { type = "sinusoid", name = "a", frequency_hz = 0.5, q = 1e-3, initial_variance = 4.0 },
                   { type = "sinusoid", name = "b", frequency_hz = 1.3, phase_rad = 0.3, variance_per_step = 1e-5, initial_variance = 4.0 } ]
        noise = [ { type = "white", variance = 0.05 } ]
    )"});
}

TEST_CASE("statsmodels oracle: NaN gaps (integrated random walk + the paper's ARMA offset)") {
    check_case({"gaps", 0.2, R"(
        signal = [ { type = "integrated_random_walk", name = "trend", q = 0.01, initial_variance = 100.0 } ]
        noise = [ { type = "arma", name = "offset", phi = [[1.0, 1.0], [-0.5, 0.0]], g = [1.1, -0.5], variance = 0.01 },
                  { type = "white", variance = 0.02 } ]
    )"});
}

TEST_CASE("statsmodels oracle: two measurements, one partly missing, shared white noise") {
    check_case({"two_channels", 1.0, R"(
        default_initial_variance = 100.0
        signal = [ { type = "random_walk", name = "common", variance_per_step = 0.01 } ]
        noise = [ { type = "gauss_markov", name = "gm", alpha = 0.05 },
                  { type = "arma", name = "arma", ar = [0.6, -0.2], ma = [0.3], variance = 0.02 },
                  { type = "white", name = "w0", variance = 0.04 },
                  { type = "white", name = "w1", variance = 0.09 },
                  { type = "white", name = "shared", variance = 0.01 } ]
        channels = [ { name = "a", components = ["common", "gm", "w0", "shared"] },
                     { name = "b", components = ["common", "arma", "w1", "shared"] } ]
    )"});
}
