// The filter on simulated data (Simulator, fixed seeds): consistency statistics, fixed-size vs
// dynamic-size agreement, irregular timestamps and the discretization cache, run-time failures.
#include "toml_value.hpp"

#include <sensorflow/estimation/kalman_filter.hpp>
#include <sensorflow/estimation/model_toml.hpp>
#include <sensorflow/estimation/simulator.hpp>

#include <doctest/doctest.h>

#include <numeric>

using namespace sensorflow;
using namespace sensorflow::estimation;

namespace {

Model model_of(const char* toml) {
    return model_from_value(test::parse_toml(toml));
}

constexpr const char* gm_plus_white = R"(
    signal = [ { type = "gauss_markov", name = "s", tau_s = 10.0, sigma = 1.0 } ]
    noise = [ { type = "white", variance = 0.25 } ]
)";

constexpr const char* two_channels = R"(
    signal = [ { type = "random_walk", name = "common", q = 0.01, initial_variance = 1.0 } ]
    noise = [ { type = "arma", name = "arma", ar = [0.6, -0.2], ma = [0.3], variance = 0.02 },
              { type = "white", name = "w0", variance = 0.04 },
              { type = "white", name = "w1", variance = 0.09 },
              { type = "white", name = "shared", variance = 0.01 } ]
    channels = [ { components = ["common", "w0", "shared"] }, { components = ["common", "arma", "w1", "shared"] } ]
)";

/// Time-averaged NIS times count, against the two-sided 99% band of chi-square(count * m)
/// (normal approximation, accurate at these degrees of freedom).
void check_nis_band(const std::vector<double>& nis, std::size_t m) {
    const double sum = std::accumulate(nis.begin(), nis.end(), 0.0);
    const double dof = static_cast<double>(nis.size() * m);
    MESSAGE("mean NIS " << sum / static_cast<double>(nis.size()) << ", expected " << m);
    CHECK(sum > dof - 2.576 * std::sqrt(2.0 * dof));
    CHECK(sum < dof + 2.576 * std::sqrt(2.0 * dof));
}

} // namespace

TEST_CASE("consistency on simulated data: NIS in its chi-square 99% band, error variance = "
          "steady-state P") {
    const Model model = model_of(gm_plus_white);
    const double dt = 0.1;
    const std::size_t count = 100000;
    Simulator sim(model, dt, 42);
    std::vector<double> z(count), truth(count), x(count), p(count), nis(count);
    sim.run(z, truth);
    auto filter = make_filter(model, {.dt = dt});
    filter->run(z, {.state = x, .covariance = p, .nis = nis});
    check_nis_band(nis, 1);

    // Skip the transient; the errors are correlated, so a long record keeps the estimate within
    // 10%.
    double sum_sq = 0.0;
    const std::size_t first = 1000;
    for (std::size_t k = first; k < count; ++k) sum_sq += (truth[k] - x[k]) * (truth[k] - x[k]);
    const double empirical = sum_sq / static_cast<double>(count - first);
    MESSAGE("error variance " << empirical << ", steady-state P " << p.back());
    CHECK(empirical == doctest::Approx(p.back()).epsilon(0.10).scale(0)); // relative
}

TEST_CASE("consistency with two channels, shared noise and ARMA: NIS band") {
    const Model model = model_of(two_channels);
    const std::size_t count = 50000;
    Simulator sim(model, 1.0, 7);
    std::vector<double> z(2 * count), nis(count);
    sim.run(z);
    auto filter = make_filter(model, {.dt = 1.0});
    filter->run(z, {.nis = nis});
    check_nis_band(nis, 2);
}

TEST_CASE("fixed-size, dynamic-size and vector-update filters agree; chunked runs equal one run") {
    const Model model = model_of(R"(
        signal = [ { type = "ramp", name = "r", initial = [0.0, 1.0] },
                   { type = "sinusoid", name = "s", frequency_hz = 0.3, q = 1e-3, initial_variance = 1.0 } ]
        noise = [ { type = "gauss_markov", name = "g", tau_s = 5.0, sigma = 0.3 }, { type = "white", variance = 0.1 } ]
    )");
    const double dt = 0.05;
    std::vector<double> z(500);
    Simulator(model, dt, 3).run(z);
    const std::size_t n = model.state_size();
    // make_filter picks the fixed size with the scalar update (dynamic size when the build lowers
    // max_fixed_states); the same update at dynamic size must agree to rounding. The general
    // update (Cholesky factor of S instead of a division) agrees to 1e-9.
    auto fixed = make_filter(model, {.dt = dt});
    sensorflow::estimation::detail::KalmanFilterImpl<Eigen::Dynamic, 1> dynamic(model, {.dt = dt});
    sensorflow::estimation::detail::KalmanFilterImpl<Eigen::Dynamic> vector(model, {.dt = dt});
    std::vector<double> x1(500 * n), x2(500 * n), x3(500 * n), s1(500), s2(500), s3(500);
    fixed->run(std::span(z).first(123),
               {.state = std::span(x1).first(123 * n), .signal = std::span(s1).first(123)});
    fixed->run(std::span(z).subspan(123),
               {.state = std::span(x1).subspan(123 * n), .signal = std::span(s1).subspan(123)});
    dynamic.run(z, {.state = x2, .signal = s2}, {});
    vector.run(z, {.state = x3, .signal = s3}, {});
    for (std::size_t i = 0; i < x1.size(); ++i) {
        CHECK(x1[i] == doctest::Approx(x2[i]).epsilon(1e-12));
        CHECK(x1[i] == doctest::Approx(x3[i]).epsilon(1e-9).scale(1.0));
    }
    for (std::size_t i = 0; i < s1.size(); ++i) {
        CHECK(s1[i] == doctest::Approx(s2[i]).epsilon(1e-12));
        CHECK(s1[i] == doctest::Approx(s3[i]).epsilon(1e-9).scale(1.0));
    }
    CHECK(fixed->samples() == 500);
}

TEST_CASE("more than 8 states use the dynamic fallback and still filter") {
    const Model model = model_of(R"(
        signal = [ { type = "polynomial", name = "p", order = 3, q = 1e-4, initial_variance = 10.0 } ]
        noise = [ { type = "arma", name = "a", ar = [0.5, 0.1, -0.1, 0.05, 0.02], variance = 0.1 },
                  { type = "white", variance = 0.1 } ]
    )");
    REQUIRE(model.state_size() == 9);
    std::vector<double> z(2000), nis(2000);
    Simulator(model, 0.1, 11).run(z);
    auto filter = make_filter(model, {.dt = 0.1});
    filter->run(z, {.nis = nis});
    const double mean = std::accumulate(nis.begin() + 100, nis.end(), 0.0) / 1900.0;
    CHECK(mean == doctest::Approx(1.0).epsilon(0.15));
}

TEST_CASE("irregular timestamps: per-step discretization, cached per distinct period") {
    const Model model = model_of(gm_plus_white);
    std::vector<double> z(1000), t(1000);
    Simulator(model, 0.1, 5).run(z);
    // Regular timestamps give the same result as the regular stream.
    for (std::size_t k = 0; k < t.size(); ++k)
        t[k] = 0.5 * static_cast<double>(k); // exact in binary
    std::vector<double> a(1000), b(1000);
    auto regular = make_filter(model, {.dt = 0.5});
    regular->run(z, {.state = a});
    auto stamped = make_filter(model, {.dt = 0.5});
    stamped->run(z, {.state = b}, t);
    for (std::size_t k = 0; k < 1000; ++k) CHECK(a[k] == doctest::Approx(b[k]).epsilon(1e-13));
    CHECK(stamped->discretizations() == 1);

    // Two alternating periods: two discretizations beyond the nominal one, whatever the length.
    auto alternating = make_filter(model, {.dt = 0.1});
    double time = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) t[k] = (time += (k % 2 ? 0.25 : 0.75));
    alternating->run(z, {}, t);
    CHECK(alternating->discretizations() == 3);
    // Non-increasing timestamps are a DataError naming the sample.
    t[500] = t[499];
    auto again = make_filter(model, {.dt = 0.1});
    CHECK_THROWS_WITH_AS(again->run(z, {}, t), doctest::Contains("sample 500"), DataError);
}

TEST_CASE("NaN measurements skip the update; the filter keeps predicting") {
    const Model model = model_of(gm_plus_white);
    std::vector<double> z(10, 0.5), x(10), p(10), llf(10), innovation(10);
    z[4] = std::numeric_limits<double>::quiet_NaN();
    auto filter = make_filter(model, {.dt = 0.1});
    filter->run(z, {.state = x, .covariance = p, .innovation = innovation, .log_likelihood = llf});
    CHECK(x[4] == doctest::Approx(std::exp(-0.01) * x[3]).epsilon(1e-15).scale(0));
    CHECK(p[4] > p[3]);
    CHECK(llf[4] == 0.0);
    CHECK(std::isnan(innovation[4]));
}

TEST_CASE("configuration and run-time failures") {
    const Model model = model_of(gm_plus_white);
    Matrix bad_p0(1, 1);
    bad_p0 << -1.0;
    CHECK_THROWS_WITH_AS(make_filter(model, {.dt = 0.1, .p0 = bad_p0}), doctest::Contains("P0"),
                         ConfigError);
    // No measurement noise and a state known exactly: S = 0 at the first sample.
    const Model degenerate = model_of(
        R"(signal = [ { type = "random_constant", name = "c", initial_variance = 0.0 } ])");
    auto filter = make_filter(degenerate);
    std::vector<double> z(3, 1.0);
    CHECK_THROWS_WITH_AS(filter->run(z), doctest::Contains("sample 0"), ProcessingError);
}

TEST_CASE("the log-likelihood total's product of determinants neither overflows nor underflows") {
    sensorflow::estimation::LogProduct product;
    double expected = 0.0;
    for (int i = 0; i < 1000; ++i) {
        const double factor = i % 3 == 0 ? 1e-300 : (i % 3 == 1 ? 1e-310 : 3e250);
        product.multiply(factor);
        expected += std::log(factor);
    }
    CHECK(product.log() == doctest::Approx(expected).epsilon(1e-12));
    sensorflow::estimation::LogProduct one;
    one.multiply(2.5);
    CHECK(one.log() == doctest::Approx(std::log(2.5)).epsilon(1e-15));
}
