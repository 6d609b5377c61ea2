// Models in the model-file syntax: every component type, errors at the offending value with the
// nearest known name, and the write/read round trip identification sinks rely on.
#include "toml_value.hpp"

#include <sensorflow/estimation/model_toml.hpp>

#include <doctest/doctest.h>

using namespace sensorflow;
using namespace sensorflow::estimation;

namespace {

ConfigError config_error_of(const char* toml) {
    try {
        const Model m = model_from_value(test::parse_toml(toml));
        m.validate(1.0);
    } catch (const ConfigError& e) {
        return e;
    }
    FAIL("no ConfigError for " << toml);
    return ConfigError("");
}

// Every component type once, with non-default parameters.
constexpr const char* every_component = R"(
default_initial_variance = 1000.0
signal = [
    { type = "ramp", name = "ramp", per_sample = true, initial = [0.0, 10.0] },
    { type = "polynomial", name = "poly", order = 2, q = 0.001, initial_variance = 5.0 },
    { type = "sinusoid", name = "sine", frequency_hz = 1.5, q = 0.01 },
    { type = "sinusoid", name = "sine2", frequency_hz = 3.0, phase_rad = 0.2, variance_per_step = 1e-4 },
    { type = "random_constant", name = "k", initial = [1.0], initial_variance = 0.01 },
]
noise = [
    { type = "gauss_markov", name = "gm", alpha = 0.01 },
    { type = "gauss_markov", name = "gm2", tau_s = 30.0, sigma = 0.2 },
    { type = "random_walk", name = "rw", q = 0.5 },
    { type = "random_walk", name = "rw2", variance_per_step = 0.25 },
    { type = "integrated_random_walk", name = "irw", sigma = 0.1 },
    { type = "integrated_random_walk", name = "irw2", q = 0.01 },
    { type = "arma", name = "ar", ar = [0.6, -0.2], ma = [0.3], variance = 0.02 },
    { type = "arma", name = "pz", poles = [[0.5, 0.5]], zeros = [0.1], sigma = 0.1 },
    { type = "arma", name = "paper", phi = [[1.0, 1.0], [-0.5, 0.0]], g = [1.1, -0.5], variance = 0.01 },
    { type = "raw", name = "raw", phi = [[0.9, 0.1], [0.0, 0.8]], q = [[0.01, 0.0], [0.0, 0.02]], h = [1.0, 0.5], initial_covariance = [[1.0, 0.1], [0.1, 1.0]] },
    { type = "continuous", name = "osc", f = [[0.0, 1.0], [-4.0, -1.2]], l = [[0.0], [1.0]], qc = [[0.5]], h = [1.0, 0.0], stationary = true },
    { type = "white", name = "w", variance = 0.1 },
    { type = "white", name = "w2", sigma = 0.2 },
]
)";

} // namespace

TEST_CASE("every component type reads, and the model validates") {
    const Model model = model_from_value(test::parse_toml(every_component));
    CHECK(model.component_count() == 18);
    CHECK(model.state_size() == 2 + 3 + 2 + 1 + 1 + 1 + 1 + 1 + 1 + 2 + 2 + 2 + 2 + 2 + 2 + 2);
    CHECK_NOTHROW(model.validate(0.01));
    CHECK(model.state_index("ramp.slope") == 1);
    CHECK(model.initial_mean()(1) == 10.0);
    CHECK(model.measurement_covariance()(0, 0) == doctest::Approx(0.1 + 0.04).scale(0));
    CHECK(model.default_initial_variance() == 1000.0);
}

TEST_CASE("round trip: to_toml() text reads back into the same model and the same text") {
    const Model model = model_from_value(test::parse_toml(every_component));
    const std::string text = to_toml(model);
    const Model again = model_from_value(test::parse_toml(text));
    CHECK(to_toml(again) == text);
    const auto n = static_cast<Eigen::Index>(model.state_size());
    for (double dt : {0.01, 0.7}) {
        Matrix phi(n, n), q(n, n), phi2(n, n), q2(n, n);
        model.transition(dt, phi, q);
        again.transition(dt, phi2, q2);
        CHECK(phi == phi2);
        CHECK(q == q2);
        CHECK(model.initial_covariance(dt) == again.initial_covariance(dt));
    }
    Matrix h(1, n), h2(1, n);
    model.measurement_matrix(0.3, h);
    again.measurement_matrix(0.3, h2);
    CHECK(h == h2);
    CHECK(model.initial_mean() == again.initial_mean());
    CHECK(model.state_names() == again.state_names());
    CHECK(model.measurement_covariance() == again.measurement_covariance());
}

TEST_CASE("round trip keeps channels") {
    const Model model = model_from_value(test::parse_toml(R"(
        signal = [ { type = "random_walk", name = "c", variance_per_step = 0.01 } ]
        noise = [ { type = "white", name = "a", variance = 0.1 }, { type = "white", name = "b", variance = 0.2 } ]
        channels = [ { name = "x", components = ["c", "a"] }, { name = "y", components = ["c", "b"] } ]
    )"));
    const Model again = model_from_value(test::parse_toml(to_toml(model)));
    CHECK(again.measurement_size() == 2);
    CHECK(again.measurement_covariance() == model.measurement_covariance());
}

TEST_CASE("unknown component type: ConfigError at the type value, with the nearest name") {
    const ConfigError e = config_error_of("noise = [ { type = \"gaus_markov\", alpha = 0.01 } ]");
    CHECK(std::string(e.what()) == "unknown model component type 'gaus_markov'");
    CHECK(e.hint() == "did you mean 'gauss_markov'?");
    CHECK(e.where().file == "model.toml");
    CHECK(e.where().line == 1);
    CHECK(e.where().column == 20);
}

TEST_CASE("unknown parameter: ConfigError at the parameter, with the nearest name") {
    const ConfigError e =
        config_error_of("noise = [\n  { type = \"gauss_markov\", tau = 3.0, sigma = 1.0 },\n]");
    CHECK(std::string(e.what()) == "unknown parameter 'tau' for a gauss_markov component");
    CHECK(e.hint() == "did you mean 'tau_s'?");
    CHECK(e.where().line == 2);
    CHECK(e.where().column == 34);
}

TEST_CASE("bad values are located") {
    SUBCASE("negative variance") {
        const ConfigError e = config_error_of("noise = [ { type = \"white\", variance = -1.0 } ]");
        CHECK(std::string(e.what()).find("variance must be >= 0") != std::string::npos);
        CHECK(e.where().column == 40);
    }
    SUBCASE("mis-sized raw q") {
        const ConfigError e = config_error_of("noise = [\n  { type = \"raw\", phi = [[0.9, 0.0], "
                                              "[0.0, 0.9]], q = [[0.1]], h = [1.0, 1.0] },\n]");
        CHECK(std::string(e.what()).find("raw q must be 2x2") != std::string::npos);
        CHECK(e.where().line == 2);
        CHECK(e.where().column == 55); // the q value
    }
    SUBCASE("non-PSD initial covariance") {
        const ConfigError e = config_error_of(
            "signal = [ { type = \"ramp\", initial_covariance = [[1.0, 2.0], [2.0, 1.0]] } ]");
        CHECK(std::string(e.what()).find("not positive semi-definite") != std::string::npos);
        CHECK(e.where().column == 50);
    }
    SUBCASE("non-stationary AR without an initial covariance") {
        const ConfigError e = config_error_of(
            "noise = [ { type = \"arma\", name = \"b\", ar = [1.1], variance = 1.0 } ]");
        CHECK(std::string(e.what()).find("'b' (arma) is not stationary") != std::string::npos);
        CHECK(e.where().column == 11);
    }
    SUBCASE("two alternatives at once") {
        const ConfigError e = config_error_of(
            "noise = [ { type = \"random_walk\", q = 1.0, variance_per_step = 1.0 } ]");
        CHECK(std::string(e.what()).find("not several") != std::string::npos);
    }
    SUBCASE("missing required parameter") {
        const ConfigError e = config_error_of("signal = [ { type = \"sinusoid\" } ]");
        CHECK(std::string(e.what()).find("needs 'frequency_hz'") != std::string::npos);
        CHECK(e.where().column == 12);
    }
    SUBCASE("unknown model key") {
        const ConfigError e = config_error_of("signals = [ { type = \"white\", variance = 1.0 } ]");
        CHECK(e.hint() == "did you mean 'signal'?");
    }
    SUBCASE("channel naming an unknown component") {
        const ConfigError e =
            config_error_of("signal = [ { type = \"random_walk\", name = \"c\", q = 1.0 } "
                            "]\nchannels = [ { components = [\"d\"] } ]");
        CHECK(std::string(e.what()).find("no component named 'd'") != std::string::npos);
        CHECK(e.where().line == 2);
    }
}
