// Extended Kalman filter for user models x_{k+1} = f(x_k, u_k) + w_k, z_k = h(x_k) + v_k, with
// fixed sizes N (states) and M (measurements). Jacobians are the user's (analytic) or from
// automatic differentiation: see autodiff_transition / autodiff_observation below.
//
// The update is optionally iterated (Bell & Cathey's iterated EKF, a Gauss-Newton search for the
// MAP state): x_{i+1} = x^- + K_i (z - h(x_i) - H_i (x^- - x_i)), until the step is below
// `tolerance` or `iterations` is reached; iterations = 1 is the ordinary EKF. The covariance update
// is the Joseph form with the last linearization. NaN elements of z are skipped, as in the linear
// filter. The reported innovation is z - h(x^-); S uses the last linearization.
#pragma once

#include "sensorflow/errors.hpp"
#include "sensorflow/estimation/autodiff_jacobian.hpp"
#include "sensorflow/estimation/kalman_core.hpp"
#include "sensorflow/estimation/linalg.hpp"

#include <functional>
#include <span>

namespace sensorflow::estimation {

template <int N, int M>
class ExtendedKalmanFilter {
public:
    static_assert(N != Eigen::Dynamic && M != Eigen::Dynamic, "the EKF has fixed sizes");
    using State = Eigen::Matrix<double, N, 1>;
    using StateMatrix = Eigen::Matrix<double, N, N>;
    using Measurement = Eigen::Matrix<double, M, 1>;
    using ObservationMatrix = Eigen::Matrix<double, M, N>;
    using MeasurementMatrix = Eigen::Matrix<double, M, M>;
    using Gain = Eigen::Matrix<double, N, M>;

    /// Writes f(x, u) and F = df/dx at x. Must not allocate (it runs per sample).
    using Transition =
        std::function<void(const State& x, std::span<const double> u, State& next, StateMatrix& F)>;
    /// Writes h(x) and H = dh/dx at x.
    using Observation =
        std::function<void(const State& x, Measurement& predicted, ObservationMatrix& H)>;

    struct Options {
        int iterations = 1;       ///< 1: EKF; more: iterated EKF
        double tolerance = 1e-10; ///< iterated EKF stops when the step's norm is below this
    };

    ExtendedKalmanFilter(Transition f, Observation h, const StateMatrix& q,
                         const MeasurementMatrix& r, const State& x0, const StateMatrix& p0,
                         Options options = {})
        : f_(std::move(f))
        , h_(std::move(h))
        , q_(q)
        , r_(r)
        , x_(x0)
        , p_(p0)
        , options_(options) {
        if (!f_ || !h_)
            throw ConfigError("the EKF needs both a transition and an observation function");
        require_psd(q, "Q (EKF process noise)");
        require_psd(r, "R (EKF measurement noise)");
        require_psd(p0, "P0 (EKF initial covariance)");
        if (options.iterations < 1)
            throw ConfigError("the EKF needs at least one update iteration");
    }

    const State& x() const { return x_; }
    const StateMatrix& p() const { return p_; }
    void set_state(const State& x, const StateMatrix& p) {
        x_ = x;
        p_ = p;
    }
    /// For models whose noise depends on the state or the input (set before predict()).
    void set_process_noise(const StateMatrix& q) { q_ = q; }
    void set_measurement_noise(const MeasurementMatrix& r) { r_ = r; }
    const Measurement& innovation() const { return v0_; }
    const MeasurementMatrix& innovation_covariance() const { return s_; }
    /// Iterations the last update took.
    int iterations_used() const { return iterations_used_; }

    void predict(std::span<const double> u = {}) {
        f_(x_, u, next_, jf_);
        x_ = next_;
        tmp_.noalias() = jf_ * p_;
        p_.noalias() = tmp_ * jf_.transpose();
        p_ += q_;
        symmetrize_p();
    }

    UpdateResult update(const Measurement& z, std::size_t sample = 0) {
        UpdateResult result;
        for (int i = 0; i < M; ++i) result.observed += std::isnan(z(i)) ? 0 : 1;
        if (result.observed == 0) return result;
        masked_r_ = r_;
        for (int i = 0; i < M; ++i)
            if (std::isnan(z(i))) {
                masked_r_.row(i).setZero();
                masked_r_.col(i).setZero();
                masked_r_(i, i) = 1.0;
            }

        const State prior = x_;
        State xi = x_;
        iterations_used_ = 0;
        for (int it = 0; it < options_.iterations; ++it) {
            h_(xi, predicted_, jh_);
            for (int i = 0; i < M; ++i)
                if (std::isnan(z(i))) jh_.row(i).setZero();
            if (it == 0)
                for (int i = 0; i < M; ++i) v0_(i) = std::isnan(z(i)) ? 0.0 : z(i) - predicted_(i);
            for (int i = 0; i < M; ++i)
                v_(i) = std::isnan(z(i)) ? 0.0 : z(i) - predicted_(i) - jh_.row(i).dot(prior - xi);
            pht_.noalias() = p_ * jh_.transpose();
            s_.noalias() = jh_ * pht_;
            s_ += masked_r_;
            llt_.compute(s_);
            if (llt_.info() != Eigen::Success || !(llt_.matrixLLT().diagonal().minCoeff() > 0.0))
                throw ProcessingError(
                    "sample " + std::to_string(sample) +
                    ": the EKF innovation covariance H P H' + R is not positive definite");
            gain_ = llt_.solve(pht_.transpose()).transpose();
            step_ = prior + gain_ * v_ - xi;
            xi += step_;
            ++iterations_used_;
            if (step_.norm() < options_.tolerance) break;
        }
        x_ = xi;
        ikh_.setIdentity();
        ikh_.noalias() -= gain_ * jh_;
        tmp_.noalias() = ikh_ * p_;
        p_.noalias() = tmp_ * ikh_.transpose();
        p_.noalias() += gain_ * masked_r_ * gain_.transpose();
        symmetrize_p();

        // The innovation statistics refer to the prior: v0 = z - h(x^-).
        result.nis = v0_.dot(llt_.solve(v0_));
        const double log_det = 2.0 * llt_.matrixLLT().diagonal().array().log().sum();
        result.log_likelihood =
            -0.5 * (static_cast<double>(result.observed) * std::log(2.0 * std::numbers::pi) +
                    log_det + result.nis);
        return result;
    }

private:
    void symmetrize_p() {
        tmp_ = p_.transpose();
        p_ = 0.5 * (p_ + tmp_);
    }

    Transition f_;
    Observation h_;
    StateMatrix q_;
    MeasurementMatrix r_, masked_r_, s_;
    State x_, next_, step_;
    StateMatrix p_, jf_, tmp_, ikh_;
    ObservationMatrix jh_;
    Measurement predicted_, v_, v0_;
    Eigen::Matrix<double, N, M> pht_;
    Gain gain_;
    Eigen::LLT<MeasurementMatrix> llt_;
    Options options_;
    int iterations_used_ = 0;
};

/// A Transition from a function generic in its scalar: fn(x, u) -> Eigen::Matrix<S, N, 1>.
template <int N, class Fn>
std::function<void(const Eigen::Matrix<double, N, 1>&, std::span<const double>,
                   Eigen::Matrix<double, N, 1>&, Eigen::Matrix<double, N, N>&)>
autodiff_transition(Fn fn) {
    return [fn](const Eigen::Matrix<double, N, 1>& x, std::span<const double> u,
                Eigen::Matrix<double, N, 1>& next, Eigen::Matrix<double, N, N>& jacobian) {
        autodiff_jacobian<N, N>([&](const auto& ax) { return fn(ax, u); }, x, next, jacobian);
    };
}

/// An Observation from a function generic in its scalar: fn(x) -> Eigen::Matrix<S, M, 1>.
template <int N, int M, class Fn>
std::function<void(const Eigen::Matrix<double, N, 1>&, Eigen::Matrix<double, M, 1>&,
                   Eigen::Matrix<double, M, N>&)>
autodiff_observation(Fn fn) {
    return [fn](const Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, M, 1>& predicted,
                Eigen::Matrix<double, M, N>& jacobian) {
        autodiff_jacobian<N, M>(fn, x, predicted, jacobian);
    };
}

} // namespace sensorflow::estimation
