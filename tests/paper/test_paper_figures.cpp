// The paper's figures 1 to 3 as graphs/paper runs them. A filter that separates signal from noise
// well on one picture can still be wrong about its own accuracy, so each graph is checked for
// consistency: its innovations must be as large as it predicts (NIS in the chi-square band) and
// its signal estimate must be as far from the truth as its own standard deviation says. One
// recording cannot show the second: the estimation error is correlated over tens of samples
// (figures 1 and 3) or, on figure 2's noise-free ramp, over the whole recording, so the error
// variance is pooled over an ensemble of recordings that differ only in their seeds.
#include "graph_test_support.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace sensorflow;
using namespace sensorflow::testing;
namespace fs = std::filesystem;

namespace {

/// The standard normal quantile, by bisection on erfc: exact to rounding, so that no band is
/// copied from a table.
double normal_quantile(double p) {
    double lo = -40.0, hi = 40.0;
    for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

/// Wilson-Hilferty (1931): (X / n)^(1/3) for X ~ chi2(n) is nearly normal with mean 1 - 2/(9n)
/// and variance 2/(9n). Its 0.5% and 99.5% quantiles are within 0.1% of the exact ones for
/// n >= 100, far closer than the width of the band for the thousands of innovations used here.
double chi2_quantile(double p, double n) {
    const double v = 2.0 / (9.0 * n);
    const double c = 1.0 - v + normal_quantile(p) * std::sqrt(v);
    return n * c * c * c;
}

/// A CSV written by csv_sink, by column name.
class Table {
public:
    explicit Table(const fs::path& file) {
        std::ifstream in(file);
        if (!in) throw std::runtime_error("cannot read " + file.string());
        std::string line;
        std::getline(in, line);
        std::stringstream header(line);
        std::string name;
        while (std::getline(header, name, ',')) {
            index_[name] = columns_.size();
            columns_.emplace_back();
        }
        while (std::getline(in, line)) {
            const char* p = line.data();
            const char* end = p + line.size();
            for (auto& column : columns_) {
                double v = 0.0;
                const auto [next, ec] = std::from_chars(p, end, v);
                if (ec != std::errc())
                    throw std::runtime_error("not a number in " + file.string() + ": " + line);
                column.push_back(v);
                p = next == end ? end : next + 1;
            }
        }
    }
    const std::vector<double>& operator[](const std::string& name) const {
        const auto it = index_.find(name);
        if (it == index_.end()) throw std::runtime_error("no column " + name);
        return columns_[it->second];
    }
    std::size_t rows() const { return columns_.empty() ? 0 : columns_.front().size(); }

private:
    std::map<std::string, std::size_t> index_;
    std::vector<std::vector<double>> columns_;
};

struct PaperGraph {
    std::string file;                     ///< in graphs/paper
    std::string csv;                      ///< what its csv_sink writes
    std::vector<std::string> seed_params; ///< the simulators' seeds, varied across the ensemble
    std::size_t burn_in;                  ///< samples left out at the start of each recording
    std::size_t runs;                     ///< recordings in the ensemble
};

// The ensemble sizes follow from how much the ratio varies between recordings: for an error
// correlated over tau samples, the mean of e^2 over n samples has a relative spread of about
// sqrt(2 tau / n). Each size below brings the ratio's standard error (printed) to under 1/3 of
// the 10% tolerance.
//
// Figure 1: tau ~ 58 samples (steady-state gain 0.0073 on e^-0.01), n = 1800: ~25% per recording,
// 100 recordings. P is within 1% of its steady state after 100 samples.
const PaperGraph fig1{"fig1.toml", "fig1.csv", {"truth.seed", "noise.seed"}, 200, 100};
// Figure 2: the ramp has no process noise, so its error is a few random numbers per recording
// (intercept and slope errors, ~50% per recording) and P keeps shrinking: there is no steady
// state. P is the same in every recording, so the ensemble still compares like with like, from
// sample 20 on, when the slope is known to ~0.01 and the prior's 10 no longer counts; 300
// recordings.
const PaperGraph fig2{"fig2.toml", "fig2.csv", {"noise.seed"}, 20, 300};
// Figure 3: tau ~ 50 samples (the amplitude errors), ~17% per recording, 60 recordings. P follows
// the sines' common 10 s period to within ~3% from 10 s (200 samples) on.
const PaperGraph fig3{"fig3.toml", "fig3.csv", {"truth.seed", "noise.seed"}, 400, 60};

struct Outcome {
    runtime::RunResult result;
    Table table;
};

Outcome run_paper_graph(const PaperGraph& g, const std::vector<std::string>& overrides,
                        const fs::path& dir) {
    runtime::GraphRequest request;
    request.graph = fs::path(SENSORFLOW_PAPER_GRAPHS) / g.file;
    request.options.overrides = overrides;
    request.options.output_dir = dir;
    runtime::Plan plan = runtime::prepare_graph(request, built_plugins());
    runtime::RunResult result = runtime::execute(plan);
    return {std::move(result), Table(dir / g.csv)};
}

void check_nis(const runtime::RunResult& r, const std::string& what) {
    const double n = figure(r, "kf", "observed_samples");
    const double mean = figure(r, "kf", "mean_nis");
    REQUIRE(n > 0);
    const double lo = chi2_quantile(0.005, n) / n, hi = chi2_quantile(0.995, n) / n;
    MESSAGE(what << ": mean NIS " << mean << " over " << n << " innovations, 99% band [" << lo
                 << ", " << hi << "]");
    CHECK(mean >= lo);
    CHECK(mean <= hi);
}

/// Runs the ensemble; checks the pooled NIS and returns mean (estimate - truth)^2 over mean
/// estimate_std^2, both over every recording and every sample after the burn-in.
double error_variance_ratio(const PaperGraph& g) {
    const fs::path dir = temp_folder();
    double e2 = 0.0, p = 0.0, nis = 0.0, innovations = 0.0;
    std::vector<double> run_e2, run_p;
    for (std::size_t run = 0; run < g.runs; ++run) {
        std::vector<std::string> overrides;
        // Seeds far from the graph's own (1, 2) and distinct per simulator.
        for (std::size_t s = 0; s < g.seed_params.size(); ++s)
            overrides.push_back(g.seed_params[s] + "=" + std::to_string(100000 * (s + 1) + run));
        const Outcome o = run_paper_graph(g, overrides, dir);
        const auto& truth = o.table["truth"];
        const auto& estimate = o.table["estimate"];
        const auto& sd = o.table["estimate_std"];
        REQUIRE(o.table.rows() > g.burn_in);
        double e2_run = 0.0, p_run = 0.0;
        for (std::size_t k = g.burn_in; k < o.table.rows(); ++k) {
            e2_run += (estimate[k] - truth[k]) * (estimate[k] - truth[k]);
            p_run += sd[k] * sd[k];
        }
        e2 += e2_run;
        p += p_run;
        run_e2.push_back(e2_run);
        run_p.push_back(p_run);
        const double n = figure(o.result, "kf", "observed_samples");
        nis += figure(o.result, "kf", "mean_nis") * n;
        innovations += n;
    }
    const double mean = nis / innovations;
    const double lo = chi2_quantile(0.005, innovations) / innovations;
    const double hi = chi2_quantile(0.995, innovations) / innovations;
    MESSAGE(g.file << " ensemble of " << g.runs << ": mean NIS " << mean << " over " << innovations
                   << " innovations, 99% band [" << lo << ", " << hi << "]");
    CHECK(mean >= lo);
    CHECK(mean <= hi);
    const double ratio = e2 / p;
    // Standard error of the ratio from the spread between recordings (a ratio estimator).
    double spread = 0.0;
    for (std::size_t r = 0; r < run_e2.size(); ++r)
        spread += (run_e2[r] - ratio * run_p[r]) * (run_e2[r] - ratio * run_p[r]);
    const double m = static_cast<double>(run_e2.size());
    const double standard_error = std::sqrt(spread / (m - 1) / m) / (p / m);
    MESSAGE(g.file << " ensemble of " << g.runs << ", burn-in " << g.burn_in
                   << ": error variance / mean P = " << ratio << " (standard error "
                   << standard_error << ")");
    return ratio;
}

} // namespace

TEST_CASE("figure 1: the Gauss-Markov filter is consistent") {
    const Outcome o = run_paper_graph(fig1, {}, temp_folder());
    check_nis(o.result, "fig1.toml");
    CHECK(std::abs(error_variance_ratio(fig1) - 1.0) <= 0.10);
}

TEST_CASE("figure 2: the ramp filter is consistent and recovers the slope from 10") {
    const Outcome o = run_paper_graph(fig2, {}, temp_folder());
    check_nis(o.result, "fig2.toml");
    const auto& truth = o.table["truth"];
    const auto& slope = o.table["slope"];
    const auto& slope_sd = o.table["slope_std"];
    const std::size_t last = o.table.rows() - 1;
    REQUIRE(last > 0);
    // The paper's true slope, per sample; the simulated ramp must be it for the check to mean
    // what the paper says.
    constexpr double true_slope = 0.001;
    double worst_step = 0.0;
    for (std::size_t k = 1; k <= last; ++k)
        worst_step = std::max(worst_step, std::abs(truth[k] - truth[k - 1] - true_slope));
    REQUIRE(worst_step < 1e-12);
    // The graph must start the filter far away, or recovering the slope would prove nothing: one
    // sample cannot tell a slope from noise, so the first estimate is still near the prior's 10.
    CHECK(std::abs(slope[0] - true_slope) > 1000 * true_slope);
    MESSAGE("fig2.toml: final slope "
            << slope[last] << " +- " << slope_sd[last] << " (true " << true_slope << ", "
            << (slope[last] - true_slope) / slope_sd[last] << " sigma); first " << slope[0]);
    CHECK(std::abs(slope[last] - true_slope) <= 3 * slope_sd[last]);
    CHECK(std::abs(error_variance_ratio(fig2) - 1.0) <= 0.10);
}

TEST_CASE("figure 3: the two-sine filter with time-varying H is consistent") {
    const Outcome o = run_paper_graph(fig3, {}, temp_folder());
    check_nis(o.result, "fig3.toml");
    CHECK(std::abs(error_variance_ratio(fig3) - 1.0) <= 0.10);
}
