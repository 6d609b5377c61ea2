// Bad input gives a clear exception (right type, message naming the problem), never a NaN.
#include "sensorflow/errors.hpp"
#include "sensorflow/identification/allan_deviation.hpp"
#include "sensorflow/identification/allan_noise_fit.hpp"
#include "sensorflow/identification/ar_estimation.hpp"
#include "sensorflow/identification/arma_fit.hpp"
#include "sensorflow/identification/arma_validation.hpp"
#include "sensorflow/identification/autocorrelation.hpp"
#include "sensorflow/identification/polynomial_detrend.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace sensorflow::identification;
using sensorflow::ConfigError;
using sensorflow::DataError;

namespace {

std::vector<double> noise(std::size_t n) {
    std::mt19937_64 rng(9);
    std::normal_distribution<double> normal;
    std::vector<double> x(n);
    for (double& v : x) v = normal(rng);
    return x;
}

} // namespace

TEST_CASE("NaN samples are refused with the index of the first one") {
    auto x = noise(5000);
    x[1234] = std::numeric_limits<double>::quiet_NaN();
    x[2000] = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_WITH_AS(allan_deviation(x, 100.0), doctest::Contains("sample 1234 is NaN"),
                         DataError);
    CHECK_THROWS_WITH_AS(yule_walker(x, 2), doctest::Contains("sample 1234 is NaN"), DataError);
    CHECK_THROWS_WITH_AS(burg(x, 2), doctest::Contains("sample 1234 is NaN"), DataError);
    CHECK_THROWS_WITH_AS(fit_arma(x, 1, 1), doctest::Contains("sample 1234 is NaN"), DataError);
    CHECK_THROWS_WITH_AS(detrend_polynomial(x, 1, 100.0), doctest::Contains("sample 1234"),
                         DataError);
    CHECK_THROWS_WITH_AS(ljung_box(x, 10, 0), doctest::Contains("sample 1234"), DataError);
    x[1234] = std::numeric_limits<double>::infinity();
    CHECK_THROWS_WITH_AS(allan_deviation(x, 100.0), doctest::Contains("sample 1234 is infinite"),
                         DataError);
}

TEST_CASE("constant records are refused") {
    const std::vector<double> x(5000, 0.25);
    CHECK_THROWS_WITH_AS(allan_deviation(x, 100.0), doctest::Contains("all 5000 samples are equal"),
                         DataError);
    CHECK_THROWS_AS(yule_walker(x, 1), DataError);
    CHECK_THROWS_AS(burg(x, 1), DataError);
    CHECK_THROWS_AS(fit_arma(x, 1, 0), DataError);
    CHECK_THROWS_AS(select_arma_order(x, 2, 2), DataError);
}

TEST_CASE("records too short for the requested cluster times or orders are refused") {
    const auto x = noise(40);
    AllanOptions options;
    options.grid = ClusterGrid::explicit_sizes;
    options.cluster_sizes = {1, 20};
    CHECK_NOTHROW(allan_deviation(x, 1.0, options));
    options.kind = AllanKind::hadamard;
    CHECK_THROWS_WITH_AS(allan_deviation(x, 1.0, options),
                         doctest::Contains("cluster size 20 needs at least 60"), DataError);
    CHECK_THROWS_AS(allan_deviation(std::vector<double>{1.0}, 1.0), DataError);
    CHECK_THROWS_WITH_AS(fit_arma(x, 3, 2), doctest::Contains("needs at least 60"), DataError);
    CHECK_THROWS_AS(burg(x, 4), DataError);
    CHECK_THROWS_AS(detrend_polynomial(std::vector<double>{1.0, 2.0}, 1, 1.0), DataError);
    // A curve with fewer cluster times than fitted parameters.
    const AllanCurve short_curve = allan_deviation(noise(64), 1.0);
    NoiseFitOptions fit;
    fit.gauss_markov = true;
    CHECK_THROWS_WITH_AS(fit_allan_noise(short_curve, fit),
                         doctest::Contains("cluster times for 7 parameters"), DataError);
}

TEST_CASE("bad options are configuration errors") {
    const auto x = noise(1000);
    CHECK_THROWS_AS(allan_deviation(x, 0.0), ConfigError);
    CHECK_THROWS_AS(allan_deviation(x, std::numeric_limits<double>::quiet_NaN()), ConfigError);
    AllanOptions options;
    options.confidence = 1.0;
    CHECK_THROWS_AS(allan_deviation(x, 1.0, options), ConfigError);
    options.confidence = 0.9;
    options.grid = ClusterGrid::explicit_sizes;
    CHECK_THROWS_AS(allan_deviation(x, 1.0, options), ConfigError); // no sizes
    options.cluster_sizes = {0, 2};
    CHECK_THROWS_AS(allan_deviation(x, 1.0, options), ConfigError);
    CHECK_THROWS_AS(yule_walker(x, 0), ConfigError);
    CHECK_THROWS_AS(ljung_box(x, 3, 3), ConfigError);
    NoiseFitOptions none;
    none.quantization = none.angle_random_walk = none.bias_instability = none.rate_random_walk =
        none.rate_ramp = false;
    CHECK_THROWS_AS(fit_allan_noise(allan_deviation(x, 1.0), none), ConfigError);
    AllanOptions hadamard;
    hadamard.kind = AllanKind::hadamard;
    CHECK_THROWS_AS(fit_allan_noise(allan_deviation(x, 1.0, hadamard)), ConfigError);
    ArmaModel explosive;
    explosive.coefficients.ar = {1.01};
    explosive.sigma2 = 1.0;
    CHECK_THROWS_WITH_AS(validate_arma(explosive, x), doctest::Contains("not stationary"),
                         ConfigError);
}

TEST_CASE("results are finite") {
    const auto x = noise(3000);
    const AllanCurve curve = allan_deviation(x, 100.0);
    for (const AllanPoint& p : curve.points) {
        CHECK(std::isfinite(p.deviation));
        CHECK(std::isfinite(p.deviation_low));
        CHECK(std::isfinite(p.deviation_high));
    }
    const ArmaFit fit = fit_arma(x, 1, 1);
    CHECK(std::isfinite(fit.log_likelihood));
    for (double se : fit.standard_errors) CHECK(std::isfinite(se));
    // Over-parametrised: AR and MA roots nearly cancel on white noise; either the Hessian is
    // usable or the fit says why it is not -- never NaN standard errors.
    const ArmaFit over = fit_arma(x, 2, 2);
    if (over.standard_errors.empty()) CHECK_FALSE(over.standard_error_problem.empty());
    for (double se : over.standard_errors) CHECK(std::isfinite(se));
}
