// NNLS against brute force over active sets; the Gauss-Markov Allan variance against the exact
// discrete-time value from its autocovariance; the noise-term fit on a simulated gyro record.
#include "sensorflow/identification/allan_deviation.hpp"
#include "sensorflow/identification/allan_noise_fit.hpp"
#include "sensorflow/identification/nnls.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace sensorflow::identification;

TEST_CASE("NNLS finds the best feasible active set") {
    std::mt19937_64 rng(5);
    std::normal_distribution<double> normal;
    for (int trial = 0; trial < 20; ++trial) {
        Eigen::MatrixXd A(25, 6);
        Eigen::VectorXd b(25);
        for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = normal(rng);
        for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = normal(rng);
        // The optimum of a convex problem: the least-squares solution on the subset of columns
        // that is feasible (all positive) and has the smallest residual.
        double best = std::numeric_limits<double>::infinity();
        Eigen::VectorXd best_x = Eigen::VectorXd::Zero(6);
        for (unsigned mask = 0; mask < 64; ++mask) {
            std::vector<Eigen::Index> cols;
            for (Eigen::Index j = 0; j < 6; ++j)
                if (mask & (1u << j)) cols.push_back(j);
            Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
            if (!cols.empty()) {
                Eigen::MatrixXd sub(25, static_cast<Eigen::Index>(cols.size()));
                for (std::size_t k = 0; k < cols.size(); ++k)
                    sub.col(static_cast<Eigen::Index>(k)) = A.col(cols[k]);
                const Eigen::VectorXd z = sub.householderQr().solve(b);
                if ((z.array() < 0.0).any()) continue;
                for (std::size_t k = 0; k < cols.size(); ++k)
                    x(cols[k]) = z(static_cast<Eigen::Index>(k));
            }
            const double r = (A * x - b).norm();
            if (r < best) {
                best = r;
                best_x = x;
            }
        }
        const NnlsResult result = nnls(A, b);
        CHECK(result.residual_norm == doctest::Approx(best).epsilon(1e-12));
        CHECK((result.solution - best_x).norm() < 1e-10);
        CHECK((result.solution.array() >= 0.0).all());
    }
}

TEST_CASE("Gauss-Markov Allan variance matches the exact discrete value when dt << T") {
    // Allan variance of the sampled process from its autocovariance sigma^2 phi^|k|:
    // s^2(m) = 1 / (2 m^2) sum_{i,j} c_i c_j gamma(|i - j|), c = (-1 x m, +1 x m).
    constexpr double sigma = 0.3, T = 2000.0, dt = 1.0;
    const double phi = std::exp(-dt / T);
    auto discrete = [&](std::size_t m) {
        // w_k = sum_i c_i c_{i+k}: pairs in the same half minus pairs across the halves.
        const auto mm = static_cast<double>(m);
        double sum = 2.0 * mm * sigma * sigma; // k = 0
        double phi_k = 1.0;
        for (std::size_t k = 1; k < 2 * m; ++k) {
            phi_k *= phi;
            const auto kk = static_cast<double>(k);
            const double w = k < m ? 2.0 * (mm - kk) - kk : -(2.0 * mm - kk);
            sum += 2.0 * w * sigma * sigma * phi_k;
        }
        return sum / (2.0 * mm * mm);
    };
    for (std::size_t m : {30, 100, 300, 1000, 3000, 10000, 30000}) {
        CAPTURE(m);
        // Sampling instead of averaging, and 1/(2 m^2) discreteness: ~ dt/T + 1/(2 m^2).
        CHECK(gauss_markov_allan_variance(sigma, T, m * dt) ==
              doctest::Approx(discrete(m)).epsilon(2e-3).scale(0));
    }
    // Below tau = 1e-3 T the library switches to a Taylor series; check it against the closed
    // form in extended precision, 1 - (3 - 4 e^-x + e^-2x) / (2x) written with expm1: its
    // relative error is then ~1e-19 / x^2 (7e-8 at x = 1e-6), not ~1e-19 / x^3 (10% there).
    for (double x : {1e-6, 1e-4, 0.9e-3}) {
        const long double xl = x;
        const long double closed = 2.0L * sigma * sigma * T / (xl * T) *
                                   (2.0L * xl + 4.0L * std::expm1(-xl) - std::expm1(-2.0L * xl)) /
                                   (2.0L * xl);
        CAPTURE(x);
        CHECK(
            gauss_markov_allan_variance(sigma, T, x * T) ==
            doctest::Approx(static_cast<double>(closed)).epsilon(x < 1e-5 ? 1e-6 : 1e-10).scale(0));
    }
}

namespace {

struct SimulatedGyro {
    double fs = 10.0;               // Hz
    double arw = 0.02;              // N, deg/s/sqrt(Hz)
    double gm_sigma = 0.01;         // deg/s
    double gm_correlation_s = 30.0; // s
    double rrw = 2e-4;              // K, deg/s/sqrt(s)
};

// White measurement noise + exact discrete Gauss-Markov + random walk, per discretize().
std::vector<double> simulate(const SimulatedGyro& g, double hours, unsigned seed) {
    const auto n = static_cast<std::size_t>(hours * 3600.0 * g.fs);
    const double dt = 1.0 / g.fs;
    const double white_sigma = g.arw * std::sqrt(g.fs);
    const double phi = std::exp(-dt / g.gm_correlation_s);
    const double gm_step = g.gm_sigma * std::sqrt(1.0 - phi * phi);
    const double rw_step = g.rrw * std::sqrt(dt);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal;
    std::vector<double> y(n);
    double gm = g.gm_sigma * normal(rng), rw = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        y[i] = white_sigma * normal(rng) + gm + rw;
        gm = phi * gm + gm_step * normal(rng);
        rw += rw_step * normal(rng);
    }
    return y;
}

} // namespace

TEST_CASE("noise-term fit recovers ARW, Gauss-Markov bias and RRW of a simulated gyro") {
    // 100 hours at 10 Hz (3.6 M samples): the rate random walk dominates from ~1000 s, and the
    // curve reaches 90000 s, enough clusters to pin K down to a few percent.
    const SimulatedGyro truth;
    // Simulated once for all subcases (doctest re-enters the test case for each).
    static const AllanCurve curve = [&] {
        const auto rate = simulate(truth, 100.0, 2024);
        AllanOptions allan;
        allan.grid = ClusterGrid::per_decade;
        allan.points_per_decade = 8;
        return allan_deviation(rate, truth.fs, allan);
    }();

    NoiseFitOptions options;
    options.quantization = false;
    options.bias_instability = false;
    options.rate_ramp = false;
    options.gauss_markov = true;
    options.rate_unit = "deg/s";
    const NoiseFitResult fit = fit_allan_noise(curve, options);
    MESSAGE("N " << fit.values.angle_random_walk << " K " << fit.values.rate_random_walk
                 << " sigma_gm " << fit.values.gauss_markov_sigma << " T "
                 << fit.values.gauss_markov_correlation_s);
    REQUIRE(fit.gauss_markov_fitted);
    CHECK(fit.values.angle_random_walk == doctest::Approx(truth.arw).epsilon(0.10).scale(0));
    CHECK(fit.values.rate_random_walk == doctest::Approx(truth.rrw).epsilon(0.10).scale(0));
    CHECK(fit.values.gauss_markov_sigma == doctest::Approx(truth.gm_sigma).epsilon(0.10).scale(0));
    CHECK(fit.values.gauss_markov_correlation_s ==
          doctest::Approx(truth.gm_correlation_s).epsilon(0.10));

    SUBCASE("units and the discrete model") {
        const auto& arw = fit.terms[static_cast<std::size_t>(NoiseTerm::angle_random_walk)];
        CHECK(arw.fitted);
        CHECK(arw.quantity.unit == "deg/s/sqrt(Hz)");
        CHECK(arw.quantity.hourly_unit == "deg/sqrt(h)");
        CHECK(*arw.quantity.hourly_value == doctest::Approx(60.0 * fit.values.angle_random_walk));
        const auto& rrw = fit.terms[static_cast<std::size_t>(NoiseTerm::rate_random_walk)];
        CHECK(rrw.quantity.unit == "deg/s/sqrt(s)");
        CHECK(rrw.quantity.hourly_unit == "deg/h/sqrt(h)");
        CHECK(*rrw.quantity.hourly_value ==
              doctest::Approx(216000.0 * fit.values.rate_random_walk));
        CHECK_FALSE(fit.terms[static_cast<std::size_t>(NoiseTerm::bias_instability)].fitted);

        const DiscreteNoiseModel& d = fit.discrete;
        CHECK(d.sample_period_s == doctest::Approx(0.1).scale(0));
        CHECK(d.white_variance ==
              doctest::Approx(std::pow(fit.values.angle_random_walk, 2) * truth.fs).scale(0));
        CHECK(d.random_walk_step_variance ==
              doctest::Approx(std::pow(fit.values.rate_random_walk, 2) * 0.1).scale(0));
        CHECK(d.gauss_markov_phi ==
              doctest::Approx(std::exp(-0.1 / fit.values.gauss_markov_correlation_s)));
        CHECK(d.gauss_markov_step_variance ==
              doctest::Approx(d.gauss_markov_variance *
                              (1.0 - d.gauss_markov_phi * d.gauss_markov_phi))
                  .scale(0));
        // The fitted curve goes through the measured one within its confidence band nearly
        // everywhere.
        std::size_t inside = 0;
        for (std::size_t k = 0; k < curve.points.size(); ++k) {
            inside += curve.points[k].deviation_low <= fit.model_deviation[k] &&
                      fit.model_deviation[k] <= curve.points[k].deviation_high;
        }
        CHECK(static_cast<double>(inside) >= 0.6 * static_cast<double>(curve.points.size()));
    }

    SUBCASE("with every standard term enabled the absent ones stay small") {
        options.quantization = options.bias_instability = options.rate_ramp = true;
        const NoiseFitResult all = fit_allan_noise(curve, options);
        MESSAGE("all terms: N " << all.values.angle_random_walk << " K "
                                << all.values.rate_random_walk << " sigma_gm "
                                << all.values.gauss_markov_sigma << " T "
                                << all.values.gauss_markov_correlation_s << " Q "
                                << all.values.quantization << " B " << all.values.bias_instability
                                << " R " << all.values.rate_ramp);
        CHECK(all.values.angle_random_walk == doctest::Approx(truth.arw).epsilon(0.10).scale(0));
        CHECK(all.values.rate_random_walk == doctest::Approx(truth.rrw).epsilon(0.10).scale(0));
    }
}

TEST_CASE("white noise alone: the fit returns N and (nearly) nothing else") {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> normal(0.0, 0.05);
    std::vector<double> rate(500000);
    for (double& v : rate) v = normal(rng);
    const AllanCurve curve = allan_deviation(rate, 100.0);
    const NoiseFitResult fit = fit_allan_noise(curve, {});
    MESSAGE("white: N " << fit.values.angle_random_walk << " K " << fit.values.rate_random_walk
                        << " Q " << fit.values.quantization << " B " << fit.values.bias_instability
                        << " R " << fit.values.rate_ramp);
    CHECK(fit.values.angle_random_walk ==
          doctest::Approx(0.05 / std::sqrt(100.0)).epsilon(0.02).scale(0));
    // Other terms contribute under 10% of the variance anywhere on the curve.
    for (std::size_t k = 0; k < curve.points.size(); ++k) {
        const double white = std::pow(fit.values.angle_random_walk, 2) / curve.points[k].tau_s;
        CHECK(std::pow(fit.model_deviation[k], 2) < 1.1 * white);
    }
}
