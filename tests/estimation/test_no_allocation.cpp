// The per-sample loops must not allocate. Eigen's runtime malloc guard checks every Eigen
// allocation; this file is its own test executable so that the guard's definition of Eigen's
// inline allocation functions does not mix with other translation units.
#define EIGEN_RUNTIME_NO_MALLOC
#include <sensorflow/estimation/components/arma.hpp>
#include <sensorflow/estimation/components/gauss_markov.hpp>
#include <sensorflow/estimation/components/sinusoid.hpp>
#include <sensorflow/estimation/components/white_noise.hpp>
#include <sensorflow/estimation/kalman_filter.hpp>

#include <doctest/doctest.h>

using namespace sensorflow::estimation;

namespace {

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
    Eigen::internal::set_is_malloc_allowed(false);
    filter.run(z, {.state = x,
                   .covariance = p,
                   .innovation = v,
                   .innovation_variance = s,
                   .nis = nis,
                   .log_likelihood = llf,
                   .signal = sig});
    Eigen::internal::set_is_malloc_allowed(true);
    CHECK(std::isfinite(x.back()));
}

} // namespace

TEST_CASE("a fixed-size filter step does not allocate (time-varying H, two channels, gaps)") {
    run_without_allocation<3>(two_channel_model(false));
}

TEST_CASE("a dynamic-size filter step does not allocate") {
    run_without_allocation<Eigen::Dynamic>(two_channel_model(true));
}
