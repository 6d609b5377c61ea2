// Yule-Walker and Burg against statsmodels (scripts/reference/identification_arma.py) to 1e-9;
// the partial-autocorrelation transforms.
#include "reference_files.hpp"

#include "sensorflow/identification/ar_estimation.hpp"
#include "sensorflow/identification/stationarity_transform.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace sensorflow::identification;

namespace {

constexpr double tolerance = 1e-9; // absolute on coefficients, relative on variances

void check_close(const std::vector<double>& actual, const std::vector<double>& expected) {
    REQUIRE(actual.size() == expected.size());
    for (std::size_t i = 0; i < actual.size(); ++i) {
        CAPTURE(i);
        CHECK(std::abs(actual[i] - expected[i]) < tolerance);
    }
}

} // namespace

TEST_CASE("Yule-Walker and Burg match statsmodels") {
    const auto reference = test::read_keyed_reference("arma_reference.csv");
    for (const std::string series : {"paper_arma21", "ar1", "white"}) {
        const auto x = test::read_series("arma_series_" + series + ".csv");
        for (unsigned p : {1u, 2u, 4u}) {
            CAPTURE(series);
            CAPTURE(p);
            const std::string order = std::to_string(p);
            const auto adjusted = yule_walker(x, p, {AutocovarianceDenominator::adjusted, true});
            check_close(adjusted.ar,
                        reference.at({series, "yule_walker_adjusted_" + order + "_ar"}));
            // statsmodels returns sigma, the square root of the innovation variance.
            const double sigma_adjusted =
                reference.at({series, "yule_walker_adjusted_" + order + "_sigma"})[0];
            CHECK(std::sqrt(adjusted.sigma2) ==
                  doctest::Approx(sigma_adjusted).epsilon(tolerance).scale(0));

            const auto mle = yule_walker(x, p); // the default: the textbook estimator
            check_close(mle.ar, reference.at({series, "yule_walker_mle_" + order + "_ar"}));
            const double sigma_mle =
                reference.at({series, "yule_walker_mle_" + order + "_sigma"})[0];
            CHECK(std::sqrt(mle.sigma2) == doctest::Approx(sigma_mle).epsilon(tolerance).scale(0));

            const auto b = burg(x, p);
            check_close(b.ar, reference.at({series, "burg_" + order + "_ar"}));
            CHECK(b.sigma2 ==
                  doctest::Approx(reference.at({series, "burg_" + order + "_sigma2"})[0])
                      .epsilon(tolerance)
                      .scale(0));
            CHECK(b.partial_autocorrelations.size() == p);
        }
    }
}

TEST_CASE("AR estimates of the paper's offset model are close to its AR(2) part") {
    // An ARMA(2,1) is not an AR(2), but with theta = -0.45 a long AR's first coefficients are
    // near phi + theta-ish; the point here is stationarity of both estimators' output.
    const auto x = test::read_series("arma_series_paper_arma21.csv");
    for (unsigned p = 1; p <= 8; ++p) {
        CHECK(is_stationary(burg(x, p).ar));
        CHECK(is_stationary(yule_walker(x, p, {AutocovarianceDenominator::mle, true}).ar));
    }
}

TEST_CASE("partial autocorrelation transforms round-trip and keep stationarity") {
    const std::vector<double> ar{1.0, -0.5}; // the paper's AR polynomial 1 - L + 0.5 L^2
    const auto pacf = partial_autocorrelations_from_ar(ar);
    // Step-down by hand: r_2 = phi_2 = -0.5, r_1 = (phi_1 + r_2 phi_1) / (1 - r_2^2) = 2/3.
    CHECK(pacf[1] == doctest::Approx(-0.5).epsilon(1e-15));
    CHECK(pacf[0] == doctest::Approx(2.0 / 3.0).epsilon(1e-15));
    const auto back = ar_from_partial_autocorrelations(pacf);
    CHECK(back[0] == doctest::Approx(1.0).epsilon(1e-15));
    CHECK(back[1] == doctest::Approx(-0.5).epsilon(1e-15));
    CHECK(is_stationary(ar));
    CHECK_FALSE(is_stationary(std::vector<double>{1.2}));
    CHECK_FALSE(is_stationary(std::vector<double>{0.5, 0.6})); // root inside the unit circle
    CHECK(is_invertible(std::vector<double>{-0.5 / 1.1}));
    CHECK_FALSE(is_invertible(std::vector<double>{-1.5}));

    const std::vector<double> u{3.0, -40.0, 0.2};
    const auto constrained = constrain_stationary(u);
    CHECK(is_stationary(constrained));
    const auto u_back = unconstrain_stationary(constrained);
    for (std::size_t i = 0; i < u.size(); ++i)
        CHECK(u_back[i] == doctest::Approx(u[i]).epsilon(1e-9));
    const auto ma = constrain_invertible(u);
    CHECK(is_invertible(ma));
    const auto ma_back = unconstrain_invertible(ma);
    for (std::size_t i = 0; i < u.size(); ++i)
        CHECK(ma_back[i] == doctest::Approx(u[i]).epsilon(1e-9));
}
