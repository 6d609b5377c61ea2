// The random error processes of the simulated gyro, each with the exact discretization of its
// continuous model, so that their statistics do not depend on the sample rate and match what an
// estimator built from the same continuous parameters assumes.
//
// Every process draws from its own generator, seeded from (seed, term): switching one term off
// (or changing its size) leaves the realizations of the others unchanged, which keeps
// comparisons between configurations paired.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace sensorflow::gyro {

/// Which error term a generator feeds; part of its seed.
enum class Term : std::uint32_t {
    white_rate = 1,
    gauss_markov = 2,
    rate_random_walk = 3,
    integrated_random_walk = 4,
    temperature = 5
};

/// Unit normal draws from one seeded generator.
class NormalStream {
public:
    void seed(std::uint64_t seed, Term term) {
        std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                          static_cast<std::uint32_t>(term)};
        rng_.seed(seq);
        normal_.reset();
    }
    double operator()() { return normal_(rng_); }

private:
    std::mt19937_64 rng_;
    std::normal_distribution<double> normal_{0.0, 1.0};
};

/// First-order Gauss-Markov: phi = exp(-dt/tau), driving variance sigma^2 (1 - phi^2), which keeps
/// the stationary variance at sigma^2 for any dt. Starts from the stationary distribution, as a
/// bias that has been running long before the recording starts.
class GaussMarkov {
public:
    void start(double sigma, double tau_s, double dt, std::uint64_t seed) {
        draw_.seed(seed, Term::gauss_markov);
        phi_ = std::exp(-dt / tau_s);
        w_sigma_ = sigma * std::sqrt(1.0 - phi_ * phi_);
        x_ = sigma * draw_();
    }
    double value() const { return x_; }
    void advance() { x_ = phi_ * x_ + w_sigma_ * draw_(); }

private:
    NormalStream draw_;
    double phi_ = 0.0, w_sigma_ = 0.0, x_ = 0.0;
};

/// Rate random walk K (unit/sqrt(s)): increments of variance K^2 dt, starting at 0, so that
/// var x(t) = K^2 t.
class RandomWalk {
public:
    void start(double k, double dt, std::uint64_t seed) {
        draw_.seed(seed, Term::rate_random_walk);
        step_sigma_ = k * std::sqrt(dt);
        x_ = 0.0;
    }
    double value() const { return x_; }
    void advance() { x_ += step_sigma_ * draw_(); }

private:
    NormalStream draw_;
    double step_sigma_ = 0.0, x_ = 0.0;
};

/// Integrated random walk x'' = w, w of density q (unit^2/s^3): state [x, x'], Phi = [[1, dt],
/// [0, 1]], Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]], drawn through the Cholesky factor of Q. Starts
/// at rest at 0, so var x(t) = q t^3 / 3 exactly at every sample.
class IntegratedRandomWalk {
public:
    void start(double q, double dt, std::uint64_t seed) {
        draw_.seed(seed, Term::integrated_random_walk);
        dt_ = dt;
        // Cholesky of q [[dt^3/3, dt^2/2], [dt^2/2, dt]]: l11 = sqrt(q dt^3/3),
        // l21 = (sqrt(3)/2) sqrt(q dt), l22 = sqrt(q dt)/2.
        const double s = std::sqrt(q * dt);
        l11_ = s * dt / std::sqrt(3.0);
        l21_ = s * std::sqrt(3.0) / 2.0;
        l22_ = s / 2.0;
        x_ = v_ = 0.0;
    }
    double value() const { return x_; }
    void advance() {
        const double a = draw_(), b = draw_();
        x_ += dt_ * v_ + l11_ * a;
        v_ += l21_ * a + l22_ * b;
    }

private:
    NormalStream draw_;
    double dt_ = 0.0, l11_ = 0.0, l21_ = 0.0, l22_ = 0.0, x_ = 0.0, v_ = 0.0;
};

} // namespace sensorflow::gyro
