// The per-sample loops must not allocate. Eigen's runtime malloc guard checks every Eigen
// allocation, and this program's operator new counts every other one (std::vector's); this file
// is its own test executable so that the guard's definition of Eigen's inline allocation
// functions does not mix with other translation units.
#define EIGEN_RUNTIME_NO_MALLOC
#include "allocation_counter.hpp"

#include <sensorflow/estimation/components/arma.hpp>
#include <sensorflow/estimation/components/gauss_markov.hpp>
#include <sensorflow/estimation/components/sinusoid.hpp>
#include <sensorflow/estimation/components/white_noise.hpp>
#include <sensorflow/estimation/kalman_filter.hpp>
#include <sensorflow/estimation/pseudo_model_ekf.hpp>

#include <doctest/doctest.h>

using namespace sensorflow::estimation;

namespace {

/// Runs f with Eigen's allocations forbidden and returns how many operator new calls it made.
template <class F>
std::size_t allocations_during(F&& f) {
    const std::size_t before = sensorflow::test::allocation_count();
    Eigen::internal::set_is_malloc_allowed(false);
    f();
    Eigen::internal::set_is_malloc_allowed(true);
    return sensorflow::test::allocation_count() - before;
}

Model two_channel_model(bool wide) {
    Model model;
    Sinusoid sine(0.7, {.strength = 1e-3, .continuous = true});
    sine.set_name("sine");
    model.add_signal(sine);
    model.add_noise(GaussMarkov::physical(3.0, 0.2));
    if (wide)
        model.add_noise(Arma::from_coefficients({0.5, 0.1, -0.1, 0.05, 0.02, 0.01, 0.01}, {}, 0.1));
    WhiteNoise w0(0.1), w1(0.2);
    w0.set_name("w0");
    w1.set_name("w1");
    model.add_noise(w0);
    model.add_noise(w1);
    model.set_channels({{"a", {"sine", "gauss_markov", "w0"}, {}}, {"b", {"sine", "w1"}, {}}});
    return model;
}

template <int N>
void run_without_allocation(const Model& model) {
    sensorflow::estimation::detail::KalmanFilterImpl<N> impl(model, {.dt = 0.01});
    Filter& filter = impl; // run()'s default arguments live on the interface
    const std::size_t n = model.state_size(), count = 200;
    std::vector<double> z(2 * count), x(n * count), p(n * n * count), v(2 * count), s(2 * count),
        nis(count), llf(count), sig(2 * count);
    for (std::size_t k = 0; k < count; ++k) {
        z[2 * k] = std::sin(0.1 * static_cast<double>(k));
        z[2 * k + 1] = k % 7 == 0 ? std::numeric_limits<double>::quiet_NaN() : 0.5; // partial gaps
    }
    CHECK(allocations_during([&] {
              filter.run(z, {.state = x,
                             .covariance = p,
                             .innovation = v,
                             .innovation_variance = s,
                             .nis = nis,
                             .log_likelihood = llf,
                             .signal = sig});
          }) == 0);
    CHECK(std::isfinite(x.back()));
}

/// An offset of the paper's ARMA(2) plus, when time_varying, a sinusoid (time-varying H_o),
/// plus, when wide, enough states for the dynamic-size code.
Model offset_model(bool time_varying, bool wide) {
    Model model;
    model.add_noise(Arma::from_coefficients({1.0, -0.5}, {}, 1e-2));
    if (time_varying) model.add_noise(Sinusoid(0.7, {.strength = 1e-3, .continuous = true}));
    if (wide)
        model.add_noise(Arma::from_coefficients({0.5, 0.1, -0.1, 0.05, 0.02, 0.01, 0.01}, {}, 0.1));
    model.add_noise(GaussMarkov::physical(3.0, 0.2));
    model.add_noise(WhiteNoise(0.1));
    return model;
}

/// Every output, irregular time steps (two periods, discretized before the guarded run) and gaps.
template <int N>
void run_pseudo_model_without_allocation(const Model& offset) {
    detail::PseudoModelImpl<N> impl(offset,
                                    {.dt = 0.01,
                                     .sensitivity_variance = 1e-4,
                                     .sensitivity_q = 1e-6,
                                     .signal_variance_per_step = 1e-4,
                                     .adaptive_gate = 9.0,
                                     .adaptive_signal_variance = 1.0},
                                    1e-2);
    PseudoModelFilter& filter = impl;
    const std::size_t n = filter.state_size(), count = 200, warm = 10, rest = count - warm;
    std::vector<double> z(count), t(count), x(n * rest), p(n * n * rest);
    std::vector<std::vector<double>> columns(10, std::vector<double>(rest));
    for (std::size_t k = 0; k < count; ++k) {
        t[k] = 0.01 * static_cast<double>(k + k / 3);
        z[k] = k % 11 == 0 ? std::numeric_limits<double>::quiet_NaN()
                           : std::sin(0.1 * static_cast<double>(k)) + (k > 100 ? 5.0 : 0.0);
    }
    PseudoModelOutputs out{.state = x, .covariance = p};
    std::span<double>* named[] = {
        &out.signal,      &out.signal_std,      &out.offset,     &out.offset_std,
        &out.sensitivity, &out.sensitivity_std, &out.innovation, &out.innovation_variance,
        &out.nis,         &out.log_likelihood};
    for (std::size_t i = 0; i < 10; ++i) *named[i] = columns[i];
    filter.run(std::span(z).first(warm), {}, std::span(t).first(warm)); // discretizes both periods
    CHECK(allocations_during([&] {
              filter.run(std::span(z).subspan(warm), out, std::span(t).subspan(warm));
          }) == 0);
    CHECK(filter.adaptations() > 0);
    CHECK(std::isfinite(filter.state()(static_cast<Eigen::Index>(n - 1))));
}

} // namespace

TEST_CASE("a fixed-size filter step does not allocate (time-varying H, two channels, gaps)") {
    run_without_allocation<3>(two_channel_model(false));
}

TEST_CASE("a dynamic-size filter step does not allocate") {
    run_without_allocation<Eigen::Dynamic>(two_channel_model(true));
}

TEST_CASE("a fixed-size pseudo-model step does not allocate (time-varying H_o, gaps, adaptation)") {
    run_pseudo_model_without_allocation<5>(offset_model(false, false)); // ARMA(2), GM
    run_pseudo_model_without_allocation<7>(offset_model(true, false));  // and a sinusoid
}

TEST_CASE("a dynamic-size pseudo-model step does not allocate") {
    run_pseudo_model_without_allocation<Eigen::Dynamic>(offset_model(true, true));
}

TEST_CASE("the allocation count sees a std::vector's allocation") {
    static std::vector<double> kept; // outlives the lambda: its allocation cannot be elided
    CHECK(allocations_during([] { kept.resize(3); }) == 1);
}
