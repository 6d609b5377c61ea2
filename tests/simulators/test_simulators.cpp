// Simulator sources: same seed same samples for any chunk size, and the statistics their
// parameters promise (docs/models.md discretizations).
#include "../runtime/graph_test_support.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numeric>

using namespace sensorflow::testing;

namespace {

std::vector<double> simulate(const std::string& source, std::size_t chunk, std::size_t samples) {
    const auto dir = temp_folder();
    const std::string g =
        "[graph]\nconnections = [\"src -> out\"]\n[blocks.src]\n" + source +
        "\nsamples = " + std::to_string(samples) +
        "\n[blocks.out]\ntype = \"csv_sink\"\npath = \"out.csv\"\ncolumns = [\"x\"]\n";
    const auto o = run_graph(g, {}, chunk, false, dir);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    std::vector<double> x;
    for (const auto& row : read_csv_numbers(dir / "out.csv")) x.push_back(row.back());
    return x;
}

double variance(const std::vector<double>& x) {
    const double m = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
    double s = 0;
    for (double v : x) s += (v - m) * (v - m);
    return s / static_cast<double>(x.size());
}

double lag1(const std::vector<double>& x) {
    const double m = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
    double num = 0, den = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        den += (x[i] - m) * (x[i] - m);
        if (i) num += (x[i] - m) * (x[i - 1] - m);
    }
    return num / den;
}

} // namespace

TEST_CASE("simulators: reproducible and chunk-size independent") {
    for (const char* src :
         {"type = \"random_walk\"\nq = 0.01", "type = \"gauss_markov\"\ntau_s = 2.0\nsigma = 1.0",
          "type = \"gauss_markov\"\nalpha = 0.1", "type = \"integrated_random_walk\"\nsigma = 1e-3",
          "type = \"arma\"\nphi = [[1.0, 1.0], [-0.5, 0.0]]\ng = [1.1, -0.5]\nvariance = 1e-2",
          "type = \"model_source\"\nmodel = { noise = [ { type = \"white\", variance = 1.0 }, { "
          "type = "
          "\"random_walk\", q = 1e-4 } ] }"}) {
        CAPTURE(src);
        const auto a = simulate(src, 4096, 3000);
        CHECK(a == simulate(src, 7, 3000));
        CHECK(a == simulate(src, 1, 3000));
    }
}

TEST_CASE("simulators: statistics") {
    // Random walk, q = 0.01 at 10 Hz: increments of variance q dt = 1e-3.
    {
        const auto x =
            simulate("type = \"random_walk\"\nq = 0.01\nsample_rate_hz = 10.0", 0, 50000);
        std::vector<double> d;
        for (std::size_t i = 1; i < x.size(); ++i) d.push_back(x[i] - x[i - 1]);
        // Relative; the standard error of a variance of n = 50000 samples is sqrt(2/n) = 0.6%.
        CHECK(variance(d) == doctest::Approx(1e-3).epsilon(0.03).scale(0));
    }
    // Gauss-Markov tau = 2 s at 10 Hz: lag-1 correlation exp(-0.05), variance sigma^2.
    {
        const auto x = simulate(
            "type = \"gauss_markov\"\ntau_s = 2.0\nsigma = 0.5\nsample_rate_hz = 10.0", 0, 200000);
        CHECK(lag1(x) == doctest::Approx(std::exp(-0.05)).epsilon(0.005));
        // Relative; AR(1) samples: standard error sqrt(2/n (1 + phi^2) / (1 - phi^2)) = 1.4%.
        CHECK(variance(x) == doctest::Approx(0.25).epsilon(0.1).scale(0));
    }
    // Paper form alpha = 0.1: phi = e^-0.1, stationary variance alpha^2 w_variance = 0.01.
    {
        const auto x = simulate("type = \"gauss_markov\"\nalpha = 0.1", 0, 200000);
        CHECK(lag1(x) == doctest::Approx(std::exp(-0.1)).epsilon(0.01));
        CHECK(variance(x) == doctest::Approx(0.01).epsilon(0.1).scale(0)); // standard error 1%
    }
    // Integrated random walk (paper form): second differences have variance sigma^2.
    {
        const auto x = simulate("type = \"integrated_random_walk\"\nsigma = 0.01", 0, 20000);
        std::vector<double> d2;
        for (std::size_t i = 2; i < x.size(); ++i) d2.push_back(x[i] - 2 * x[i - 1] + x[i - 2]);
        CHECK(variance(d2) == doctest::Approx(1e-4).epsilon(0.05).scale(0)); // sqrt(2/n) = 1%
    }
    // AR(1) a = 0.6, var e = 1: variance 1 / (1 - 0.36).
    {
        const auto x = simulate("type = \"arma\"\nar = [0.6]\nvariance = 1.0", 0, 100000);
        CHECK(lag1(x) == doctest::Approx(0.6).epsilon(0.02));
        CHECK(variance(x) == doctest::Approx(1.0 / 0.64).epsilon(0.05));
    }
}

TEST_CASE("simulators: configuration errors at the parameter") {
    const auto d = graph_errors("[graph]\nconnections = [\"src -> out\"]\n[blocks.src]\ntype = "
                                "\"gauss_markov\"\ntau_s = 2.0\nalpha = 0.1\nsamples = 10\n"
                                "[blocks.out]\ntype = \"null\"\n");
    CHECK_FALSE(d.format().empty());
    const auto u = graph_errors("[graph]\nconnections = [\"src -> out\"]\n[blocks.src]\ntype = "
                                "\"arma\"\nar = [1.5]\nvariance = 1.0\nsamples = 10\n"
                                "[blocks.out]\ntype = \"null\"\n");
    CHECK_FALSE(u.format().empty());
}
