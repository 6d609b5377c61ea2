// Model components: closed-form discretizations against Van Loan, stationary covariances against
// closed forms, the paper's literal forms, ARMA spellings. Tolerance 1e-12 unless stated.
#include <sensorflow/estimation/components/arma.hpp>
#include <sensorflow/estimation/components/continuous_state_space.hpp>
#include <sensorflow/estimation/components/gauss_markov.hpp>
#include <sensorflow/estimation/components/integrated_random_walk.hpp>
#include <sensorflow/estimation/components/polynomial_trend.hpp>
#include <sensorflow/estimation/components/random_walk.hpp>
#include <sensorflow/estimation/components/sinusoid.hpp>

#include <doctest/doctest.h>

#include <numbers>

using namespace sensorflow;
using namespace sensorflow::estimation;

namespace {

Discretization discretize(const Component& c, double dt) {
    const auto n = static_cast<Eigen::Index>(c.state_size());
    Discretization d{Matrix(n, n), Matrix(n, n)};
    c.transition(dt, d.phi, d.q);
    return d;
}

void check_close(const Matrix& a, const Matrix& b, double tol) {
    REQUIRE(a.rows() == b.rows());
    REQUIRE(a.cols() == b.cols());
    const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
    CHECK((a - b).cwiseAbs().maxCoeff() <= tol * scale);
}

} // namespace

TEST_CASE("Gauss-Markov physical form equals Van Loan of dx = -x/tau dt + sqrt(2 sigma^2/tau) dB") {
    const double tau = 3.0, sigma = 0.7;
    for (double dt : {0.001, 0.1, 2.5}) {
        const Discretization closed = discretize(GaussMarkov::physical(tau, sigma), dt);
        const Discretization exact =
            van_loan(Matrix::Constant(1, 1, -1.0 / tau), Matrix::Identity(1, 1),
                     Matrix::Constant(1, 1, 2.0 * sigma * sigma / tau), dt);
        check_close(closed.phi, exact.phi, 1e-12);
        check_close(closed.q, exact.q, 1e-12);
    }
    // Stationary variance sigma^2 whatever dt.
    CHECK(GaussMarkov::physical(tau, sigma).initial_covariance(0.1, 1e6)(0, 0) ==
          doctest::Approx(sigma * sigma).epsilon(1e-12));
}

TEST_CASE("Gauss-Markov paper form is the literal x+ = e^-a x + a sqrt(1 - e^-2a) w") {
    const double alpha = 0.01;
    const GaussMarkov gm = GaussMarkov::paper(alpha);
    for (double dt : {1.0, 0.01}) { // the paper's form is per step: dt does not enter
        const Discretization d = discretize(gm, dt);
        CHECK(d.phi(0, 0) == std::exp(-alpha));
        const double g = alpha * std::sqrt(1.0 - std::exp(-2.0 * alpha));
        CHECK(d.q(0, 0) == doctest::Approx(g * g).epsilon(1e-14).scale(0));
    }
    CHECK(gm.noise_input(1.0)(0, 0) ==
          doctest::Approx(alpha * std::sqrt(1.0 - std::exp(-2.0 * alpha))).scale(0));
    // Stationary variance of that recursion: g^2 / (1 - e^-2a) = alpha^2.
    CHECK(gm.initial_covariance(1.0, 1e6)(0, 0) ==
          doctest::Approx(alpha * alpha).epsilon(1e-10).scale(0));
    CHECK_THROWS_AS(GaussMarkov::paper(0.0), ConfigError);
    CHECK_THROWS_AS(GaussMarkov::physical(-1.0, 1.0), ConfigError);
}

TEST_CASE("integrated random walk: continuous form equals Van Loan, paper form is per step") {
    const double q = 0.37;
    Matrix f(2, 2);
    f << 0, 1, 0, 0;
    Matrix l(2, 1);
    l << 0, 1;
    for (double dt : {0.01, 0.5, 3.0}) {
        const Discretization closed = discretize(IntegratedRandomWalk::continuous(q), dt);
        const Discretization exact = van_loan(f, l, Matrix::Constant(1, 1, q), dt);
        check_close(closed.phi, exact.phi, 1e-12);
        check_close(closed.q, exact.q, 1e-12);
    }
    const IntegratedRandomWalk paper = IntegratedRandomWalk::paper(0.2);
    const Discretization d = discretize(paper, 0.01);
    Matrix phi(2, 2), qq(2, 2);
    phi << 1, 1, 0, 1;
    qq << 0, 0, 0, 0.04;
    check_close(d.phi, phi, 0.0);
    check_close(d.q, qq, 1e-15);
    CHECK(paper.noise_input(1.0)(0, 0) == 0.0);
    CHECK(paper.noise_input(1.0)(1, 0) == 0.2);
}

TEST_CASE("polynomial trend with noise on the highest derivative equals Van Loan") {
    for (int order : {0, 1, 2, 3}) {
        const auto n = order + 1;
        Matrix f = Matrix::Zero(n, n);
        for (int i = 0; i + 1 < n; ++i) f(i, i + 1) = 1.0;
        Matrix l = Matrix::Zero(n, 1);
        l(n - 1, 0) = 1.0;
        for (double dt : {0.05, 1.0, 2.0}) {
            INFO("order " << order << " dt " << dt);
            const Discretization closed = discretize(PolynomialTrend(order, 0.3), dt);
            const Discretization exact = van_loan(f, l, Matrix::Constant(1, 1, 0.3), dt);
            check_close(closed.phi, exact.phi, 1e-12);
            check_close(closed.q, exact.q, 1e-11);
        }
    }
    // The paper's ramp: [[1, 1], [0, 1]] per sample, no noise.
    const Discretization ramp = discretize(PolynomialTrend::ramp(0.0, true), 0.1);
    CHECK(ramp.phi(0, 1) == 1.0);
    CHECK(ramp.q.cwiseAbs().maxCoeff() == 0.0);
    CHECK(PolynomialTrend(2).state_names() ==
          std::vector<std::string>{"value", "slope", "curvature"});
}

TEST_CASE("random walk from a density equals Van Loan with F = 0") {
    const Discretization closed = discretize(RandomWalk::density(2.0), 0.25);
    const Discretization exact =
        van_loan(Matrix::Zero(1, 1), Matrix::Identity(1, 1), Matrix::Constant(1, 1, 2.0), 0.25);
    check_close(closed.q, exact.q, 1e-14);
    CHECK(discretize(RandomWalk::per_step(0.3), 7.0).q(0, 0) == 0.3);
}

TEST_CASE("ARMA: the paper's explicit matrices have poles 0.5 +- 0.5i and a zero at 0.5/1.1") {
    Matrix phi(2, 2);
    phi << 1, 1, -0.5, 0;
    Vector g(2);
    g << 1.1, -0.5;
    const Arma paper(phi, g, 0.01);
    Eigen::EigenSolver<Matrix> eig(phi);
    for (Eigen::Index i = 0; i < 2; ++i) {
        CHECK(eig.eigenvalues()(i).real() == doctest::Approx(0.5));
        CHECK(std::abs(eig.eigenvalues()(i).imag()) == doctest::Approx(0.5));
    }
    // Transfer function (first state / w) = (1.1 z - 0.5) / (z^2 - z + 0.5): the same as
    // poles 0.5 +- 0.5i, zero 0.5/1.1, gain 1.1, whose unit-gain state space is
    // from_poles_zeros; so the stationary variances differ by exactly 1.1^2.
    const Arma spelled = Arma::from_poles_zeros({{0.5, 0.5}}, {{0.5 / 1.1, 0.0}}, 0.01);
    const double v_paper = paper.initial_covariance(1.0, 0.0)(0, 0);
    const double v_spelled = spelled.initial_covariance(1.0, 0.0)(0, 0);
    CHECK(v_paper == doctest::Approx(1.1 * 1.1 * v_spelled).epsilon(1e-12).scale(0));
}

TEST_CASE("ARMA(1,1) stationary variance matches sigma^2 (1 + 2ab + b^2) / (1 - a^2)") {
    const double a = 0.8, b = 0.4, var = 0.5;
    const Arma arma = Arma::from_coefficients({a}, {b}, var);
    CHECK(arma.state_size() == 2);
    CHECK(arma.initial_covariance(1.0, 0.0)(0, 0) ==
          doctest::Approx(var * (1 + 2 * a * b + b * b) / (1 - a * a)).epsilon(1e-12));
    // Poles/zeros spell the same model: pole a, zero -b.
    const Arma same = Arma::from_poles_zeros({{a, 0.0}}, {{-b, 0.0}}, var);
    check_close(same.phi(), arma.phi(), 1e-15);
    check_close(same.g(), arma.g(), 1e-15);
}

TEST_CASE("non-stationary ARMA without an initial covariance is a ConfigError") {
    const Arma explosive = Arma::from_coefficients({1.2}, {}, 1.0);
    CHECK_THROWS_WITH_AS(explosive.initial_covariance(1.0, 1e6),
                         doctest::Contains("not stationary"), ConfigError);
    Arma given = explosive;
    given.set_initial({.mean = {}, .variance = 4.0, .covariance = {}});
    CHECK(given.initial_covariance(1.0, 1e6)(0, 0) == 4.0);
}

TEST_CASE("sinusoid: time-varying H row and amplitude random walk") {
    const Sinusoid free_phase(2.0, {.strength = 1e-3, .continuous = true});
    RowVector h(2);
    free_phase.output_row(0.1, h);
    CHECK(h(0) == doctest::Approx(std::sin(2 * std::numbers::pi * 0.2)));
    CHECK(h(1) == doctest::Approx(std::cos(2 * std::numbers::pi * 0.2)));
    CHECK(discretize(free_phase, 0.5).q(1, 1) == doctest::Approx(5e-4).scale(0));
    const Sinusoid known_phase(2.0, {}, 0.3);
    RowVector h1(1);
    known_phase.output_row(0.1, h1);
    CHECK(h1(0) == doctest::Approx(std::sin(2 * std::numbers::pi * 0.2 + 0.3)));
    CHECK(discretize(known_phase, 0.5).q(0, 0) == 0.0); // no noise given: a random constant
}

TEST_CASE("continuous state space and Lyapunov: a damped oscillator's stationary covariance") {
    // dx = [[0, 1], [-w^2, -2 z w]] x dt + [0, 1]' dB, E dB^2 = qc dt. Continuous stationary
    // covariance: diag(qc / (4 z w^3), qc / (4 z w)); the discrete Lyapunov solve of the exact
    // discretization must reproduce it at any dt.
    const double w = 2.0, z = 0.3, qc = 0.5;
    Matrix f(2, 2);
    f << 0, 1, -w * w, -2 * z * w;
    Matrix l(2, 1);
    l << 0, 1;
    RowVector h(2);
    h << 1, 0;
    const ContinuousStateSpace osc(f, l, Matrix::Constant(1, 1, qc), h, true);
    for (double dt : {0.01, 0.3}) {
        const Matrix p = osc.initial_covariance(dt, 0.0);
        CHECK(p(0, 0) == doctest::Approx(qc / (4 * z * w * w * w)).epsilon(1e-9).scale(0));
        CHECK(p(1, 1) == doctest::Approx(qc / (4 * z * w)).epsilon(1e-9).scale(0));
        CHECK(std::abs(p(0, 1)) < 1e-10);
    }
}

TEST_CASE("require_psd names the matrix") {
    Matrix bad(2, 2);
    bad << 1, 2, 2, 1; // eigenvalues 3 and -1
    CHECK_THROWS_WITH_AS(require_psd(bad, "Q of component 'x'"),
                         doctest::Contains("Q of component 'x' is not positive semi-definite"),
                         ConfigError);
    Matrix asym(2, 2);
    asym << 1, 0.5, 0, 1;
    CHECK_THROWS_WITH_AS(require_psd(asym, "R"), doctest::Contains("R is not symmetric"),
                         ConfigError);
}
