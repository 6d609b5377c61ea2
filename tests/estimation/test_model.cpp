// Composition of components into a Model: block-diagonal Phi/Q, H rows, R, names, contributions.
#include <sensorflow/estimation/components/gauss_markov.hpp>
#include <sensorflow/estimation/components/polynomial_trend.hpp>
#include <sensorflow/estimation/components/random_walk.hpp>
#include <sensorflow/estimation/components/sinusoid.hpp>
#include <sensorflow/estimation/components/white_noise.hpp>
#include <sensorflow/estimation/model.hpp>

#include <doctest/doctest.h>

using namespace sensorflow;
using namespace sensorflow::estimation;

namespace {

template <class C>
C named(C c, const std::string& name) {
    c.set_name(name);
    return c;
}

Model paper_fig2_model() {
    Model model;
    model.add_signal(named(PolynomialTrend::ramp(0.0, true), "ramp"));
    model.add_noise(named(GaussMarkov::physical(20.0, 0.05), "gm"));
    model.add_noise(WhiteNoise(0.1));
    return model;
}

} // namespace

TEST_CASE("a model is block-diagonal in its components") {
    const Model model = paper_fig2_model();
    REQUIRE(model.state_size() == 3);
    CHECK(model.state_names() == std::vector<std::string>{"ramp.value", "ramp.slope", "gm.value"});
    CHECK(model.state_index("ramp.slope") == 1);
    CHECK(model.states_of("gm").offset == 2);
    CHECK(model.component(2).name() == "white"); // unnamed components take their type's name

    Matrix phi(3, 3), q(3, 3);
    model.transition(0.1, phi, q);
    Matrix expected_phi(3, 3);
    expected_phi << 1, 1, 0, 0, 1, 0, 0, 0, std::exp(-0.1 / 20.0);
    CHECK((phi - expected_phi).cwiseAbs().maxCoeff() == 0.0);
    CHECK(q(2, 2) == doctest::Approx(0.0025 * -std::expm1(-0.2 / 20.0)).scale(0));
    CHECK(q.topLeftCorner(2, 2).cwiseAbs().maxCoeff() == 0.0);

    Matrix h(1, 3), hs(1, 3);
    model.measurement_matrix(0.0, h);
    model.signal_matrix(0.0, hs);
    CHECK(h == (Matrix(1, 3) << 1, 0, 1).finished());
    CHECK(hs == (Matrix(1, 3) << 1, 0, 0).finished());
    CHECK(model.measurement_covariance()(0, 0) == 0.1);

    RowVector contribution(3);
    model.contribution_row(1, 0.0, 0, contribution);
    CHECK(contribution == (RowVector(3) << 0, 0, 1).finished());

    const Matrix p0 = model.initial_covariance(0.1);
    CHECK(p0(0, 0) == model.default_initial_variance());
    CHECK(p0(2, 2) == doctest::Approx(0.0025).scale(0)); // stationary
    CHECK(p0(0, 2) == 0.0);
}

TEST_CASE("names: duplicates rejected, unknown ones get the nearest suggestion") {
    Model model = paper_fig2_model();
    CHECK_THROWS_WITH_AS(model.add_noise(named(WhiteNoise(1.0), "gm")),
                         doctest::Contains("two components are named 'gm'"), ConfigError);
    model.add_noise(WhiteNoise(1.0));
    CHECK(model.component(3).name() == "white_2");
    try {
        (void)model.state_index("ramp.slop");
        FAIL("no exception");
    } catch (const ConfigError& e) {
        CHECK(e.hint() == "did you mean 'ramp.slope'?");
    }
}

TEST_CASE("vector measurements: channels pick components, shared white noise correlates R") {
    Model model;
    model.add_signal(named(RandomWalk::per_step(0.01), "common"));
    model.add_noise(named(GaussMarkov::paper(0.05), "gm"));
    model.add_noise(named(WhiteNoise(0.04), "w0"));
    model.add_noise(named(WhiteNoise(0.09), "w1"));
    model.add_noise(named(WhiteNoise(0.01), "shared"));
    model.set_channels(
        {{"a", {"common", "gm", "w0", "shared"}, {}}, {"b", {"common", "w1", "shared"}, {}}});
    REQUIRE(model.measurement_size() == 2);
    Matrix h(2, 2);
    model.measurement_matrix(0.0, h);
    CHECK(h == (Matrix(2, 2) << 1, 1, 1, 0).finished());
    const Matrix r = model.measurement_covariance();
    CHECK(r(0, 0) == doctest::Approx(0.05).scale(0));
    CHECK(r(1, 1) == doctest::Approx(0.10).scale(0));
    CHECK(r(0, 1) == doctest::Approx(0.01).scale(0));
    CHECK_THROWS_WITH_AS(model.set_channels({{"c", {"comon"}, {}}}),
                         doctest::Contains("no component named 'comon'"), ConfigError);
}

TEST_CASE("validate: bad period, empty state, non-PSD initial covariance") {
    Model white_only;
    white_only.add_noise(WhiteNoise(0.1));
    CHECK_THROWS_WITH_AS(white_only.validate(1.0), doctest::Contains("no state"), ConfigError);
    CHECK_THROWS_WITH_AS(paper_fig2_model().validate(0.0), doctest::Contains("sample period"),
                         ConfigError);
    PolynomialTrend ramp = PolynomialTrend::ramp();
    Matrix bad(2, 2);
    bad << 1, 3, 3, 1;
    CHECK_THROWS_WITH_AS(
        ramp.set_initial({.mean = {}, .variance = {}, .covariance = bad}),
        doctest::Contains("initial covariance of '' is not positive semi-definite"), ConfigError);
}

TEST_CASE("time-varying output is detected and evaluated at t") {
    Model model;
    model.add_signal(named(Sinusoid(0.25), "s"));
    CHECK(model.time_varying_output());
    Matrix h(1, 2);
    model.measurement_matrix(1.0, h); // 2 pi 0.25 = pi/2
    CHECK(h(0, 0) == doctest::Approx(1.0));
    CHECK(h(0, 1) == doctest::Approx(0.0));
}
