// The EKF: AutoDiff Jacobians against central differences, the EKF on a linear model against the
// linear filter, and the iterated update's fixed point (the MAP condition).
#include <sensorflow/estimation/extended_kalman_filter.hpp>

#include <doctest/doctest.h>

using namespace sensorflow;
using namespace sensorflow::estimation;

namespace {

// The paper's pseudo-model measurement a_m = k a + b (state: k, b, a) plus a nonlinear second
// output, to exercise a 2x3 Jacobian.
auto pseudo_measurement = [](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    Eigen::Matrix<S, 2, 1> z;
    z(0) = x(0) * x(2) + x(1);
    z(1) = sin(x(0)) * exp(x(1) * x(2) / S(4.0));
    return z;
};

// Pseudo-model signal equation a = (a_m - b) / k with the input a_m, and a random-walk k and b.
auto pseudo_transition = [](const auto& x, std::span<const double> u) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    Eigen::Matrix<S, 3, 1> next;
    next(0) = x(0);
    next(1) = x(1);
    next(2) = (S(u[0]) - x(1)) / x(0);
    return next;
};

template <int Out, class Fn>
Eigen::Matrix<double, Out, 3> central_differences(Fn fn, const Eigen::Vector3d& x) {
    Eigen::Matrix<double, Out, 3> j;
    for (int i = 0; i < 3; ++i) {
        const double h = 1e-6 * std::max(1.0, std::abs(x(i)));
        Eigen::Vector3d up = x, down = x;
        up(i) += h;
        down(i) -= h;
        j.col(i) = (fn(up) - fn(down)) / (2 * h);
    }
    return j;
}

} // namespace

TEST_CASE("AutoDiff Jacobians equal central differences (relative 1e-7)") {
    const Eigen::Vector3d x(1.3, -0.4, 2.1);
    Eigen::Vector2d value;
    Eigen::Matrix<double, 2, 3> jacobian;
    autodiff_jacobian<3, 2>(pseudo_measurement, x, value, jacobian);
    CHECK((value - pseudo_measurement(x)).norm() == 0.0);
    const auto numeric =
        central_differences<2>([](const Eigen::Vector3d& v) { return pseudo_measurement(v); }, x);
    CHECK((jacobian - numeric).cwiseAbs().maxCoeff() <=
          1e-7 * std::max(1.0, numeric.cwiseAbs().maxCoeff()));

    const double am = 3.0;
    auto f = autodiff_transition<3>(pseudo_transition);
    Eigen::Vector3d next;
    Eigen::Matrix3d jf;
    const double u[] = {am};
    f(x, u, next, jf);
    const auto numeric_f = central_differences<3>(
        [&](const Eigen::Vector3d& v) {
            return Eigen::Vector3d(pseudo_transition(v, std::span<const double>(u)));
        },
        x);
    CHECK((jf - numeric_f).cwiseAbs().maxCoeff() <=
          1e-7 * std::max(1.0, numeric_f.cwiseAbs().maxCoeff()));
    // Analytic check of the signal row: d a / d (k, b) = (-(a_m - b) / k^2, -1 / k).
    CHECK(jf(2, 0) == doctest::Approx(-(am - x(1)) / (x(0) * x(0))));
    CHECK(jf(2, 1) == doctest::Approx(-1.0 / x(0)));
}

TEST_CASE("EKF on a linear model equals the linear Kalman filter") {
    Eigen::Matrix2d phi;
    phi << 1.0, 0.1, 0.0, 0.95;
    Eigen::Matrix<double, 1, 2> h;
    h << 1.0, 0.5;
    const Eigen::Matrix2d q = Eigen::Vector2d(1e-3, 2e-3).asDiagonal();
    const Eigen::Matrix<double, 1, 1> r = Eigen::Matrix<double, 1, 1>::Constant(0.04);
    const Eigen::Vector2d x0(0.1, -0.2);
    const Eigen::Matrix2d p0 = Eigen::Matrix2d::Identity();

    // Analytic Jacobians for f, AutoDiff for h: both paths are exercised.
    ExtendedKalmanFilter<2, 1> ekf(
        [&](const Eigen::Vector2d& x, std::span<const double>, Eigen::Vector2d& next,
            Eigen::Matrix2d& jf) {
            next = phi * x;
            jf = phi;
        },
        autodiff_observation<2, 1>([&](const auto& x) {
            using S = typename std::decay_t<decltype(x)>::Scalar;
            return Eigen::Matrix<S, 1, 1>(S(h(0)) * x(0) + S(h(1)) * x(1));
        }),
        q, r, x0, p0);

    KalmanCore<2> kf(2, 1);
    kf.x() = x0;
    kf.p() = p0;
    kf.phi() = phi;
    kf.q() = q;
    kf.h() = h;
    kf.r() = Matrix::Constant(1, 1,
                              r(0, 0)); // element-wise: GCC 12 misreads a 1x1 fixed-to-dynamic copy
    for (int k = 0; k < 50; ++k) {
        const double z = std::sin(0.3 * k);
        ekf.predict();
        kf.predict();
        const UpdateResult a =
            ekf.update(Eigen::Matrix<double, 1, 1>::Constant(z), static_cast<std::size_t>(k));
        const UpdateResult b = kf.update(&z, static_cast<std::size_t>(k));
        CHECK((ekf.x() - kf.x()).norm() <= 1e-13);
        CHECK((ekf.p() - kf.p()).norm() <= 1e-13);
        CHECK(a.log_likelihood == doctest::Approx(b.log_likelihood).epsilon(1e-13));
    }
}

TEST_CASE("iterated EKF converges to the MAP state of the update") {
    // Range-like measurement z = |x|^2 / 2 of a 2-state prior: strongly nonlinear.
    auto range = [](const auto& x) {
        using S = typename std::decay_t<decltype(x)>::Scalar;
        return Eigen::Matrix<S, 1, 1>((x(0) * x(0) + x(1) * x(1)) / S(2.0));
    };
    auto identity = [](const Eigen::Vector2d& x, std::span<const double>, Eigen::Vector2d& next,
                       Eigen::Matrix2d& jf) {
        next = x;
        jf.setIdentity();
    };
    const Eigen::Vector2d prior(1.0, 0.5);
    const Eigen::Matrix2d p(Eigen::Vector2d(0.5, 0.3).asDiagonal());
    const Eigen::Matrix<double, 1, 1> r = Eigen::Matrix<double, 1, 1>::Constant(0.01);
    const Eigen::Matrix<double, 1, 1> z = Eigen::Matrix<double, 1, 1>::Constant(2.0);

    ExtendedKalmanFilter<2, 1> iterated(identity, autodiff_observation<2, 1>(range),
                                        Eigen::Matrix2d::Zero(), r, prior, p,
                                        {.iterations = 50, .tolerance = 1e-13});
    iterated.update(z);
    ExtendedKalmanFilter<2, 1> plain(identity, autodiff_observation<2, 1>(range),
                                     Eigen::Matrix2d::Zero(), r, prior, p);
    plain.update(z);
    CHECK(iterated.iterations_used() > 1);
    CHECK(plain.iterations_used() == 1);

    // MAP gradient: H' R^-1 (z - h(x)) - P^-1 (x - prior) = 0 at the iterated estimate, not at the
    // plain one.
    auto gradient_norm = [&](const Eigen::Vector2d& x) {
        Eigen::Matrix<double, 1, 1> hx;
        Eigen::Matrix<double, 1, 2> jh;
        autodiff_jacobian<2, 1>(range, x, hx, jh);
        const Eigen::Vector2d g = jh.transpose() * ((z - hx) / r(0, 0)) - p.ldlt().solve(x - prior);
        return g.norm();
    };
    CHECK(gradient_norm(iterated.x()) < 1e-8);
    CHECK(gradient_norm(plain.x()) > 1e-3);
}

TEST_CASE("EKF: NaN skips the update, bad covariances are rejected") {
    auto identity = [](const Eigen::Vector2d& x, std::span<const double>, Eigen::Vector2d& next,
                       Eigen::Matrix2d& jf) {
        next = x;
        jf.setIdentity();
    };
    auto obs = [](const Eigen::Vector2d& x, Eigen::Vector2d& zp, Eigen::Matrix2d& jh) {
        zp = x;
        jh.setIdentity();
    };
    const Eigen::Matrix2d eye = Eigen::Matrix2d::Identity();
    ExtendedKalmanFilter<2, 2> ekf(identity, obs, 0.1 * eye, eye, Eigen::Vector2d::Zero(), eye);
    ekf.predict();
    const UpdateResult r =
        ekf.update(Eigen::Vector2d(1.0, std::numeric_limits<double>::quiet_NaN()));
    CHECK(r.observed == 1);
    CHECK(ekf.x()(1) == 0.0);
    CHECK(ekf.x()(0) == doctest::Approx(1.1 / 2.1));
    Eigen::Matrix2d bad;
    bad << 1, 2, 2, 1;
    CHECK_THROWS_WITH_AS(
        (ExtendedKalmanFilter<2, 2>(identity, obs, bad, eye, Eigen::Vector2d::Zero(), eye)),
        doctest::Contains("Q (EKF process noise)"), ConfigError);
}
