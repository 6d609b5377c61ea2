// First-order exponential smoothing against scipy.signal.lfilter([a], [1, a - 1], x).
#include "reference_csv.hpp"
#include "sensorflow/dsp/exponential_smoother.hpp"
#include "sensorflow/dsp/filter_design_error.hpp"
#include "sensorflow/dsp/sos_filter.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <vector>

#include <cmath>

using namespace sensorflow::dsp;
using sensorflow::dsp::test::read_reference;
using sensorflow::dsp::test::reference_input;
using sensorflow::dsp::test::relative_max_error;

TEST_CASE("exponential smoothing: alpha, smoother and its SOS form match scipy") {
    const auto parameters = read_reference("exponential_smoothing.csv");
    const double tau = parameters.numbers("tau_s")[0];
    const double fs = parameters.numbers("fs_hz")[0];
    const double alpha = exponential_smoothing_alpha(tau, fs);
    CHECK(alpha == doctest::Approx(parameters.numbers("alpha")[0]).epsilon(1e-15).scale(0));

    const auto x = reference_input();
    const auto expected = read_reference("exponential_smoothing_out.csv").numbers("lfilter");
    std::vector<double> y(x.size());
    ExponentialSmoother smoother(alpha);
    for (std::size_t start = 0; start < x.size(); start += 7) {
        const std::size_t n = std::min<std::size_t>(7, x.size() - start);
        smoother.process(std::span(x).subspan(start, n), std::span(y).subspan(start, n));
    }
    CHECK(relative_max_error(y, expected) <= 1e-12);

    SosFilter as_sos(Sos{exponential_smoothing_section(tau, fs)});
    as_sos.process(x, y);
    CHECK(relative_max_error(y, expected) <= 1e-12);
}

TEST_CASE("a step reaches 1 - 1/e after one time constant") {
    const double fs = 1000.0, tau = 0.05;
    ExponentialSmoother smoother(exponential_smoothing_alpha(tau, fs));
    std::vector<double> step(50, 1.0), y(50); // 50 samples = 0.05 s
    smoother.process(step, y);
    CHECK(y.back() == doctest::Approx(1.0 - std::exp(-1.0)).epsilon(1e-12));
    smoother.reset(3.0);
    CHECK(smoother.output() == 3.0);
}

TEST_CASE("exponential smoothing rejects non-positive time constants and rates") {
    CHECK_THROWS_AS(exponential_smoothing_alpha(0.0, 100.0), FilterDesignError);
    CHECK_THROWS_AS(exponential_smoothing_alpha(-1.0, 100.0), FilterDesignError);
    CHECK_THROWS_AS(exponential_smoothing_alpha(1.0, 0.0), FilterDesignError);
    CHECK_THROWS_AS(ExponentialSmoother(1.5), FilterDesignError);
    CHECK_THROWS_AS(ExponentialSmoother(0.0), FilterDesignError);
}
