// Draws sample paths of a Model from exactly the Phi, Q, H and R the filter uses, so that
// simulator sources and filter tests agree on what a model means.
//
// Start: components that are stationary, or that state an initial variance/covariance, start from
// N(initial mean, that covariance); the others (ramps, random walks without one) start exactly at
// their initial mean (the filter's large default P0 expresses ignorance, not a spread to draw
// from). Each sample: x_k = Phi x_{k-1} + w_k, z_k = H(t_k) x_k + v_k, as the filter assumes.
#pragma once

#include "sensorflow/estimation/model.hpp"

#include <random>
#include <span>
#include <stdexcept>

namespace sensorflow::estimation {

class Simulator {
public:
    Simulator(const Model& model, double dt, std::uint64_t seed, double t0 = 0.0)
        : model_(model)
        , dt_(dt)
        , t0_(t0)
        , rng_(seed) {
        model_.validate(dt);
        const auto n = static_cast<Eigen::Index>(model_.state_size());
        const auto m = static_cast<Eigen::Index>(model_.measurement_size());
        phi_.resize(n, n);
        Matrix q(n, n);
        model_.transition(dt, phi_, q);
        q_root_ = psd_square_root(q);
        r_root_ = psd_square_root(model_.measurement_covariance());
        h_.resize(m, n);
        signal_h_.resize(m, n);
        model_.measurement_matrix(t0, h_);
        model_.signal_matrix(t0, signal_h_);
        x_ = model_.initial_mean();
        normal_n_.resize(n);
        normal_m_.resize(m);
        next_.resize(n);
        draw(normal_n_);
        x_ += psd_square_root(model_.initial_covariance(dt, 0.0)) * normal_n_;
    }

    /// Draws z.size() / m samples: z (m per sample), and optionally the true states (n per sample)
    /// and the true signal (m per sample: H_signal x).
    void run(std::span<double> z, std::span<double> states = {}, std::span<double> signal = {}) {
        const std::size_t m = model_.measurement_size(), n = model_.state_size();
        if (z.size() % m != 0)
            throw std::invalid_argument("simulator output is not a multiple of m");
        const std::size_t count = z.size() / m;
        if (!states.empty() && states.size() < count * n)
            throw std::invalid_argument("simulator state output too small");
        if (!signal.empty() && signal.size() < count * m)
            throw std::invalid_argument("simulator signal output too small");
        const bool time_varying = model_.time_varying_output();
        for (std::size_t k = 0; k < count; ++k) {
            if (time_varying) {
                const double t = t0_ + static_cast<double>(sample_) * dt_;
                model_.measurement_matrix(t, h_);
                model_.signal_matrix(t, signal_h_);
            }
            draw(normal_n_);
            next_.noalias() = phi_ * x_;
            next_.noalias() += q_root_ * normal_n_;
            x_ = next_;
            draw(normal_m_);
            for (std::size_t i = 0; i < m; ++i) {
                const auto ii = static_cast<Eigen::Index>(i);
                z[k * m + i] = h_.row(ii).dot(x_) + r_root_.row(ii).dot(normal_m_);
                if (!signal.empty()) signal[k * m + i] = signal_h_.row(ii).dot(x_);
            }
            if (!states.empty())
                for (std::size_t i = 0; i < n; ++i)
                    states[k * n + i] = x_(static_cast<Eigen::Index>(i));
            ++sample_;
        }
    }
    const Vector& state() const { return x_; }

private:
    void draw(Vector& v) {
        for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = normal_(rng_);
    }

    Model model_;
    double dt_, t0_;
    std::mt19937_64 rng_;
    std::normal_distribution<double> normal_;
    Matrix phi_, q_root_, r_root_, h_, signal_h_;
    Vector x_, normal_n_, normal_m_, next_;
    std::size_t sample_ = 0;
};

} // namespace sensorflow::estimation
