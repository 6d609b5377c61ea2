// Polynomial detrending on centred time: exact recovery of a known trend, and conditioning on a
// long record where raw powers of t would not survive.
#include "sensorflow/identification/polynomial_detrend.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>

using namespace sensorflow::identification;

TEST_CASE("a cubic trend on 1 hour at 100 Hz is recovered and removed") {
    constexpr double fs = 100.0;
    const std::size_t n = 360000;
    // Coefficients in powers of (t - centre) with centre the record's middle, in s.
    const double centre = 0.5 * static_cast<double>(n - 1) / fs;
    const std::vector<double> truth{2.0, 1e-4, -3e-8, 4e-11};
    std::mt19937_64 rng(1);
    std::normal_distribution<double> noise(0.0, 1e-3);
    std::vector<double> x(n), clean(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double u = static_cast<double>(i) / fs - centre;
        clean[i] = truth[0] + u * (truth[1] + u * (truth[2] + u * truth[3]));
        x[i] = clean[i] + noise(rng);
    }
    const Detrended d = detrend_polynomial(x, 3, fs);
    CHECK(d.trend.centre_s == doctest::Approx(centre).epsilon(1e-15));
    // Standard errors of the coefficients are ~1e-3 / sqrt(n) / h^k: tolerances a few of them.
    const double h = centre;
    for (std::size_t k = 0; k < 4; ++k) {
        CAPTURE(k);
        CHECK(std::abs(d.trend.coefficients[k] - truth[k]) <
              15.0 * 1e-3 / std::sqrt(static_cast<double>(n)) /
                  std::pow(h, static_cast<double>(k)));
    }
    double residual_ss = 0.0;
    for (double r : d.residuals) residual_ss += r * r;
    // Relative; the rms of n samples has a relative standard error 1/sqrt(2n) = 0.12%.
    CHECK(std::sqrt(residual_ss / static_cast<double>(n)) ==
          doctest::Approx(1e-3).epsilon(0.01).scale(0));
    // At the record's edge a cubic fit's standard deviation is ~4 sigma / sqrt(n) = 7e-6.
    CHECK(std::abs(d.trend.evaluate(0.0) - clean[0]) < 5e-5);
}

TEST_CASE("a noise-free polynomial leaves residuals at rounding level") {
    std::vector<double> x(1000);
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double t = static_cast<double>(i) / 10.0;
        x[i] = 1.0 - 0.5 * t + 0.01 * t * t;
    }
    const Detrended d = detrend_polynomial(x, 2, 10.0);
    for (double r : d.residuals) CHECK(std::abs(r) < 1e-12);
    // Back to powers of t about 0: trend(t) = sum c_k (t - c)^k must reproduce the input.
    for (std::size_t i = 0; i < x.size(); i += 97)
        CHECK(d.trend.evaluate(static_cast<double>(i) / 10.0) ==
              doctest::Approx(x[i]).epsilon(1e-12));
}
