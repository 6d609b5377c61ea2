// ARMA likelihood, fit, order selection, diagnostics and validation. References: statsmodels'
// ARIMA(x, order=(p,0,q), trend='n').fit() and acorr_ljungbox on the series that
// scripts/reference/identification_arma.py writes; theory for the paper's offset model.
#include "reference_files.hpp"

#include "sensorflow/identification/arma_fit.hpp"
#include "sensorflow/identification/arma_validation.hpp"
#include "sensorflow/identification/autocorrelation.hpp"

#include <doctest/doctest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>

using namespace sensorflow::identification;

namespace {

// The paper's offset model, section 4.2, in its state-space form.
std::vector<double> simulate_paper_offset(std::size_t n, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> w(0.0, 0.1); // variance 1e-2
    double b1 = 0.0, b2 = 0.0;
    std::vector<double> out;
    for (std::size_t k = 0; k < n + 500; ++k) { // 500 samples of burn-in
        if (k >= 500) out.push_back(b1);
        const double noise = w(rng);
        const double next1 = b1 + b2 + 1.1 * noise;
        const double next2 = -0.5 * b1 - 0.5 * noise;
        b1 = next1;
        b2 = next2;
    }
    return out;
}

// Its ARMA(2,1) form: (1 - L + 0.5 L^2) b1 = (1 + theta L) e, theta = -0.5/1.1, var e = 1.21e-2.
const ArmaCoefficients paper_arma{{1.0, -0.5}, {-0.5 / 1.1}};
constexpr double paper_sigma2 = 1.21e-2;

struct StatsmodelsFit {
    std::vector<double> params; // ar..., ma..., sigma2
    double llf = 0.0;
    std::vector<double> bse_hessian;
};

StatsmodelsFit statsmodels_fit(const test::KeyedReference& reference, const std::string& series,
                               unsigned q) {
    StatsmodelsFit fit;
    fit.params = reference.at({series, "arima_ar"});
    if (q > 0) {
        const auto& ma = reference.at({series, "arima_ma"});
        fit.params.insert(fit.params.end(), ma.begin(), ma.end());
    }
    fit.params.push_back(reference.at({series, "arima_sigma2"})[0]);
    fit.llf = reference.at({series, "arima_llf"})[0];
    fit.bse_hessian = reference.at({series, "arima_bse_hessian"});
    return fit;
}

} // namespace

TEST_CASE("the paper's state-space offset model has the ARMA(2,1) form used here") {
    // Autocovariances of b1 from the state-space form by fixed-point iteration of the Lyapunov
    // equation P = Phi P Phi' + 1e-2 G G', against those of the ARMA form.
    Eigen::Matrix2d Phi;
    Phi << 1.0, 1.0, -0.5, 0.0;
    const Eigen::Vector2d G(1.1, -0.5);
    Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
    for (int i = 0; i < 2000; ++i) P = Phi * P * Phi.transpose() + 1e-2 * G * G.transpose();
    const auto gamma = arma_autocovariance(paper_arma, paper_sigma2, 6);
    Eigen::Matrix2d PhiK_P = P;
    for (std::size_t k = 0; k <= 6; ++k) {
        CAPTURE(k);
        CHECK(gamma[k] == doctest::Approx(PhiK_P(0, 0)).epsilon(1e-12).scale(0));
        PhiK_P = Phi * PhiK_P;
    }
}

TEST_CASE("exact likelihood equals statsmodels' at statsmodels' estimates") {
    const auto reference = test::read_keyed_reference("arma_reference.csv");
    for (const auto& [series, p, q] : {std::tuple{std::string("paper_arma21"), 2u, 1u},
                                       std::tuple{std::string("ar1"), 1u, 0u}}) {
        CAPTURE(series);
        const auto x = test::read_series("arma_series_" + series + ".csv");
        const StatsmodelsFit sm = statsmodels_fit(reference, series, q);
        ArmaCoefficients c{{sm.params.begin(), sm.params.begin() + p},
                           {sm.params.begin() + p, sm.params.begin() + p + q}};
        const ArmaInnovations innovations = arma_innovations(x, c);
        CHECK(innovations.log_likelihood(sm.params.back()) ==
              doctest::Approx(sm.llf).epsilon(1e-10));
    }
}

TEST_CASE("ARMA maximum likelihood agrees with statsmodels and covers the truth") {
    const auto reference = test::read_keyed_reference("arma_reference.csv");
    struct Case {
        std::string series;
        unsigned p, q;
        std::vector<double> truth; // ar..., ma..., sigma2
    };
    for (const Case& c : {Case{"paper_arma21", 2, 1, {1.0, -0.5, -0.5 / 1.1, paper_sigma2}},
                          Case{"ar1", 1, 0, {0.8, 0.25}}}) {
        CAPTURE(c.series);
        const auto x = test::read_series("arma_series_" + c.series + ".csv");
        const StatsmodelsFit sm = statsmodels_fit(reference, c.series, c.q);
        const ArmaFit fit = fit_arma(x, c.p, c.q);
        std::vector<double> ours = fit.model.coefficients.ar;
        ours.insert(ours.end(), fit.model.coefficients.ma.begin(), fit.model.coefficients.ma.end());
        ours.push_back(fit.model.sigma2);
        REQUIRE(ours.size() == sm.params.size());
        REQUIRE(fit.standard_errors.size() == ours.size());
        for (std::size_t i = 0; i < ours.size(); ++i) {
            CAPTURE(i);
            const bool is_variance = i + 1 == ours.size();
            // 1e-3 on coefficients, 1e-3 relative on sigma2.
            CHECK(std::abs(ours[i] - sm.params[i]) < (is_variance ? 1e-3 * sm.params[i] : 1e-3));
            // Both are numerical Hessians at (nearly) the same point: 2% covers the step noise.
            CHECK(fit.standard_errors[i] ==
                  doctest::Approx(sm.bse_hessian[i]).epsilon(0.02).scale(0));
            CHECK(std::abs(ours[i] - c.truth[i]) < 2.0 * fit.standard_errors[i]);
        }
        // Ours is a maximum at least as high as statsmodels' (up to its optimiser tolerance).
        CHECK(fit.log_likelihood > sm.llf - 1e-6 * std::abs(sm.llf));
        CHECK(fit.log_likelihood < sm.llf + 1e-4 * std::abs(sm.llf));
        CHECK(fit.converged);
        CHECK(fit.whiteness.white);
        CHECK(fit.bic == doctest::Approx(-2.0 * fit.log_likelihood +
                                         static_cast<double>(c.p + c.q + 1) *
                                             std::log(static_cast<double>(x.size()))));
    }
}

TEST_CASE("Ljung-Box statistic and p-value match statsmodels' acorr_ljungbox") {
    const auto reference = test::read_keyed_reference("arma_reference.csv");
    for (const std::string series : {"paper_arma21", "ar1", "white"}) {
        const auto x = test::read_series("arma_series_" + series + ".csv");
        for (const auto& [lags, model_df] : {std::pair{10u, 0u}, std::pair{20u, 3u}}) {
            CAPTURE(series);
            CAPTURE(lags);
            const std::string key =
                "ljung_box_" + std::to_string(lags) + "_" + std::to_string(model_df);
            const LjungBoxTest test = ljung_box(x, lags, model_df);
            CHECK(test.statistic ==
                  doctest::Approx(reference.at({series, key + "_stat"})[0]).epsilon(1e-10));
            const double p = reference.at({series, key + "_pvalue"})[0];
            CHECK(std::abs(test.p_value - p) < 1e-10 + 1e-9 * p);
            CHECK(test.degrees_of_freedom == lags - model_df);
        }
    }
}

TEST_CASE("BIC selects ARMA(2,1) for the paper's offset model on at least 9 of 10 seeds") {
    int correct = 0;
    for (unsigned seed = 1; seed <= 10; ++seed) {
        const auto x = simulate_paper_offset(2000, seed);
        const OrderSelection selection = select_arma_order(x, 3, 2);
        CHECK(selection.candidates.size() == 12);
        MESSAGE("seed " << seed << ": ARMA(" << selection.best.model.p() << ","
                        << selection.best.model.q() << ")");
        correct += selection.best.model.p() == 2 && selection.best.model.q() == 1;
    }
    CHECK(correct >= 9);
}

TEST_CASE("a fitted model validates on other batches of the same process, not on another process") {
    const auto training = simulate_paper_offset(3000, 101);
    const ArmaFit fit = fit_arma(training, 2, 1);
    for (unsigned seed : {102u, 103u, 104u}) {
        const auto batch = simulate_paper_offset(3000, seed);
        const ArmaValidation v = validate_arma(fit.model, batch);
        CAPTURE(seed);
        CHECK(v.variance_ratio == doctest::Approx(1.0).epsilon(0.1));
        CHECK(v.whiteness.ljung_box.p_value > 0.01);
        CHECK(v.log_likelihood_per_sample ==
              doctest::Approx(fit.log_likelihood / 3000.0).epsilon(0.05));
    }
    // An AR(1) with phi = 0.95 and the same variance scale is not this process.
    std::mt19937_64 rng(7);
    std::normal_distribution<double> e(0.0, 0.05);
    std::vector<double> other(3000);
    double state = 0.0;
    for (double& v : other) v = state = 0.95 * state + e(rng);
    const ArmaValidation wrong = validate_arma(fit.model, other);
    CHECK_FALSE(wrong.whiteness.white);
    CHECK(wrong.log_likelihood_per_sample < fit.log_likelihood / 3000.0 - 0.1);
}

TEST_CASE("Hannan-Rissanen starts near the maximum-likelihood estimate") {
    const auto x = test::read_series("arma_series_paper_arma21.csv");
    const auto hr = hannan_rissanen(x, 2, 1);
    const ArmaFit fit = fit_arma(x, 2, 1);
    CHECK(hr.long_ar_order == 68); // floor(ln(4000)^2)
    for (std::size_t i = 0; i < 2; ++i)
        CHECK(std::abs(hr.coefficients.ar[i] - fit.model.coefficients.ar[i]) < 0.1);
    CHECK(std::abs(hr.coefficients.ma[0] - fit.model.coefficients.ma[0]) < 0.1);
    CHECK(hr.sigma2 == doctest::Approx(fit.model.sigma2).epsilon(0.05).scale(0));
}
