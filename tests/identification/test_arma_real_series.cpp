// ARMA fits of short real series (sunspots 309, Nile 100, US inflation 203 samples) against
// statsmodels' exact-likelihood ARIMA, best of several starts
// (scripts/reference/identification_arma_real.py): every mixed model fits below 350 samples
// (Hannan-Rissanen's long AR used to exceed what Burg accepts), the maximum is the global one
// statsmodels finds, the ML mean and AIC/BIC are statsmodels', and Yule-Walker's two
// autocovariance estimators are its "mle" (the textbook one, our default) and "adjusted".
#include "reference_files.hpp"

#include "sensorflow/identification/ar_estimation.hpp"
#include "sensorflow/identification/arma_fit.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <utility>

using namespace sensorflow::identification;

namespace {

const auto& real_reference() {
    static const auto r = test::read_keyed_reference("arma_real_reference.csv");
    return r;
}

double reference_value(const std::string& series, const std::string& quantity) {
    return real_reference().at({series, quantity}).at(0);
}

} // namespace

TEST_CASE("ARMA on short real series: log-likelihood, mean, AIC and BIC as statsmodels'") {
    const std::pair<unsigned, unsigned> orders[] = {{1, 1}, {2, 1}, {1, 2}, {2, 2}, {3, 2}};
    for (const std::string series : {"sunspots", "nile", "inflation"}) {
        const auto x = test::read_series("arma_real_" + series + ".csv");
        for (const auto& [p, q] : orders) {
            CAPTURE(series);
            CAPTURE(p);
            CAPTURE(q);
            const std::string tag = "arma" + std::to_string(p) + std::to_string(q);
            ArmaFitOptions ml;
            ml.mean = ArmaMean::maximum_likelihood;
            const ArmaFit fit = fit_arma(x, p, q, ml);
            const double llf = reference_value(series, tag + "_ml_llf");
            // statsmodels' optimiser stops within ~1e-5 of the maximum; a higher value here
            // would be statsmodels at a local maximum, a lower one ours.
            CHECK(fit.log_likelihood > llf - 2e-4);
            CHECK(fit.log_likelihood < llf + 1e-2);
            CHECK(fit.aic ==
                  doctest::Approx(reference_value(series, tag + "_ml_aic")).epsilon(1e-6));
            CHECK(fit.bic ==
                  doctest::Approx(reference_value(series, tag + "_ml_bic")).epsilon(1e-6));
            // The mean is flat in the likelihood to within its standard error; compare on that
            // scale.
            REQUIRE(fit.standard_errors.size() == p + q + 2);
            CHECK(std::abs(fit.model.mean - reference_value(series, tag + "_ml_mean")) <
                  0.05 * fit.standard_errors.back());

            ArmaFitOptions sample;
            sample.mean = ArmaMean::sample;
            const ArmaFit centred = fit_arma(x, p, q, sample);
            const double llf_sample = reference_value(series, tag + "_sample_llf");
            CHECK(centred.log_likelihood > llf_sample - 2e-4);
            CHECK(centred.log_likelihood < llf_sample + 1e-2);
            CHECK(fit.log_likelihood >= centred.log_likelihood - 1e-9); // one more free parameter
        }
    }
}

TEST_CASE("ARMA order selection on 100-309 samples: every candidate with an MA term fits") {
    for (const std::string series : {"sunspots", "nile", "inflation"}) {
        CAPTURE(series);
        const auto x = test::read_series("arma_real_" + series + ".csv");
        ArmaFitOptions options;
        options.mean = ArmaMean::sample;
        const OrderSelection s = select_arma_order(x, 3, 2, options);
        for (const OrderCandidate& c : s.candidates) {
            CAPTURE(c.p);
            CAPTURE(c.q);
            CHECK(c.problem.empty());
        }
    }
}

TEST_CASE("Yule-Walker: the textbook autocovariance by default, the adjusted one as an option") {
    for (const std::string series : {"sunspots", "nile", "inflation"}) {
        const auto x = test::read_series("arma_real_" + series + ".csv");
        for (unsigned p : {1u, 2u, 3u}) {
            CAPTURE(series);
            CAPTURE(p);
            const std::string order = std::to_string(p);
            const ArEstimate textbook = yule_walker(x, p);
            const ArEstimate adjusted =
                yule_walker(x, p, {AutocovarianceDenominator::adjusted, true});
            const auto& want_textbook =
                real_reference().at({series, "yule_walker_mle_" + order + "_ar"});
            const auto& want_adjusted =
                real_reference().at({series, "yule_walker_adjusted_" + order + "_ar"});
            for (unsigned i = 0; i < p; ++i) {
                CHECK(textbook.ar[i] == doctest::Approx(want_textbook[i]).epsilon(1e-10));
                CHECK(adjusted.ar[i] == doctest::Approx(want_adjusted[i]).epsilon(1e-10));
            }
            CHECK(textbook.sigma2 ==
                  doctest::Approx(reference_value(series, "yule_walker_mle_" + order + "_sigma2"))
                      .epsilon(1e-10));
        }
    }
}
