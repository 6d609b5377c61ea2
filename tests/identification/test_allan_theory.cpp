// Allan curves of simulated white noise and random walk against their exact (discrete-time)
// theory, judged by the curves' own confidence intervals; the cluster grids; speed on 8 h of
// 100 Hz data.
#include "sensorflow/identification/allan_deviation.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <random>

using namespace sensorflow::identification;

namespace {

std::vector<double> white_noise(std::size_t n, double sigma, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0.0, sigma);
    std::vector<double> y(n);
    for (double& v : y) v = normal(rng);
    return y;
}

std::vector<double> random_walk(std::size_t n, double step_sigma, unsigned seed) {
    auto y = white_noise(n, step_sigma, seed);
    for (std::size_t i = 1; i < n; ++i) y[i] += y[i - 1];
    return y;
}

// Share of points whose interval holds the theoretical deviation, and whether all of them hold
// it at the wider `loose_confidence`.
template <class Theory>
void check_against_theory(std::span<const double> rate, AllanOptions options, Theory theory) {
    constexpr double fs = 100.0;
    options.confidence = 0.95;
    const AllanCurve curve = allan_deviation(rate, fs, options);
    options.confidence = 0.999;
    const AllanCurve loose = allan_deviation(rate, fs, options);
    REQUIRE(curve.points.size() >= 10);
    std::size_t inside = 0;
    for (std::size_t k = 0; k < curve.points.size(); ++k) {
        const AllanPoint& point = curve.points[k];
        const double expected = theory(point.m);
        CAPTURE(point.m);
        CAPTURE(point.deviation);
        CAPTURE(expected);
        CHECK(point.deviation_low < point.deviation);
        CHECK(point.deviation < point.deviation_high);
        if (point.deviation_low <= expected && expected <= point.deviation_high) ++inside;
        CHECK(loose.points[k].deviation_low <= expected);
        CHECK(expected <= loose.points[k].deviation_high);
    }
    // 95% intervals: at least 80% of the (correlated) points must hold the truth.
    CHECK(static_cast<double>(inside) >= 0.8 * static_cast<double>(curve.points.size()));
}

} // namespace

TEST_CASE("white-noise Allan and Hadamard deviations follow sigma / sqrt(m)") {
    constexpr double sigma = 0.5;
    const auto rate = white_noise(200000, sigma, 11);
    auto theory = [&](std::size_t m) { return sigma / std::sqrt(static_cast<double>(m)); };
    AllanOptions options;
    SUBCASE("overlapping Allan, noise type from the slope") {
        check_against_theory(rate, options, theory);
    }
    SUBCASE("overlapping Allan, noise type given") {
        options.noise = PowerLawNoise::white_frequency;
        check_against_theory(rate, options, theory);
    }
    SUBCASE("overlapping Hadamard") {
        options.kind = AllanKind::hadamard;
        check_against_theory(rate, options, theory);
    }
    SUBCASE("the slope picks white frequency noise") {
        const auto curve = allan_deviation(rate, 100.0, options);
        std::size_t white = 0;
        for (const auto& point : curve.points)
            white += point.noise == PowerLawNoise::white_frequency;
        CHECK(white >= curve.points.size() - 1);
    }
}

TEST_CASE("random-walk Allan deviation follows q (2 m^2 + 1) / (6 m)") {
    // Exact for a discrete random walk with step variance q (-> K^2 tau / 3 for large m).
    constexpr double step_sigma = 0.01;
    const auto rate = random_walk(100000, step_sigma, 12);
    auto theory = [&](std::size_t m) {
        const double mm = static_cast<double>(m);
        return std::sqrt(step_sigma * step_sigma * (2.0 * mm * mm + 1.0) / (6.0 * mm));
    };
    AllanOptions options;
    options.grid = ClusterGrid::per_decade;
    options.points_per_decade = 5;
    check_against_theory(rate, options, theory);
}

TEST_CASE("cluster grids stop where enough disjoint clusters remain") {
    AllanOptions options;
    const auto octaves = cluster_sizes(1000, options);
    CHECK(octaves.front() == 1);
    CHECK(octaves.back() == 128); // 1000 / 4 = 250
    for (std::size_t k = 1; k < octaves.size(); ++k) CHECK(octaves[k] == 2 * octaves[k - 1]);

    options.grid = ClusterGrid::per_decade;
    options.points_per_decade = 10;
    const auto decade = cluster_sizes(100000, options);
    CHECK(decade.front() == 1);
    CHECK(decade.back() == 19953); // 10^4.4 = 25119 > 100000 / 4
    for (std::size_t k = 1; k < decade.size(); ++k) CHECK(decade[k] > decade[k - 1]);
    // Above m = 10 all ten points of a decade are distinct.
    CHECK(std::count_if(decade.begin(), decade.end(),
                        [](std::size_t m) { return m >= 100 && m < 1000; }) == 10);
}

TEST_CASE("8 hours at 100 Hz: every octave well under a second") {
    const auto rate = white_noise(8 * 3600 * 100, 0.1, 13);
    for (AllanKind kind : {AllanKind::overlapping, AllanKind::modified, AllanKind::hadamard}) {
        AllanOptions options;
        options.kind = kind;
        // CPU time, not wall time: the test machine is shared with parallel builds.
        const std::clock_t start = std::clock();
        const AllanCurve curve = allan_deviation(rate, 100.0, options);
        const double seconds = static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
        MESSAGE("kind " << static_cast<int>(kind) << ": " << curve.points.size()
                        << " cluster times in " << seconds << " s");
        CHECK(curve.points.size() == 20);
#ifdef NDEBUG
        CHECK(seconds < 1.0);
#endif
    }
}
