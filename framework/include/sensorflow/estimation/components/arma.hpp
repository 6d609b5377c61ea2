// ARMA(p, q) noise in state-space form, x_{k+1} = Phi x_k + G w_k, output = first state,
// var w_k = variance. Three ways in:
//  - explicit (Phi, G), as the paper's section 4.2 writes its offset model;
//  - AR/MA coefficients of y_k = sum a_i y_{k-i} + e_k + sum b_j e_{k-j}: the companion form with
//    Phi's first column a and ones on the superdiagonal, G = [1, b_1, ..., b_{r-1}]
//    (r = max(p, q + 1); Harvey's form, the one statsmodels' SARIMAX uses);
//  - poles and zeros: a = coefficients of prod(1 - p_i z^-1), b of prod(1 - z_j z^-1).
// Stationary by default (P0 = solution of the discrete Lyapunov equation); a non-stationary one
// needs an explicit initial covariance.
#pragma once

#include "sensorflow/estimation/component.hpp"

#include <complex>

namespace sensorflow::estimation {

class Arma : public ComponentBase<Arma> {
public:
    Arma(Matrix phi, Vector g, double variance)
        : phi_(std::move(phi))
        , g_(std::move(g))
        , variance_(variance) {
        if (phi_.rows() == 0 || phi_.rows() != phi_.cols())
            throw ConfigError("ARMA phi must be a non-empty square matrix, it is " +
                              std::to_string(phi_.rows()) + "x" + std::to_string(phi_.cols()));
        if (g_.size() != phi_.rows())
            throw ConfigError("ARMA g has " + std::to_string(g_.size()) + " entries, phi is " +
                              std::to_string(phi_.rows()) + "x" + std::to_string(phi_.cols()));
        if (!phi_.allFinite() || !g_.allFinite())
            throw ConfigError("ARMA phi and g must be finite");
        if (!(variance >= 0.0) || !std::isfinite(variance))
            throw ConfigError("ARMA variance must be a finite number >= 0");
    }

    static Arma from_coefficients(const std::vector<double>& ar, const std::vector<double>& ma,
                                  double variance) {
        const std::size_t r = std::max(ar.size(), ma.size() + 1);
        Matrix phi = Matrix::Zero(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(r));
        Vector g = Vector::Zero(static_cast<Eigen::Index>(r));
        for (std::size_t i = 0; i < ar.size(); ++i) phi(static_cast<Eigen::Index>(i), 0) = ar[i];
        for (std::size_t i = 0; i + 1 < r; ++i)
            phi(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i + 1)) = 1.0;
        g(0) = 1.0;
        for (std::size_t j = 0; j < ma.size(); ++j) g(static_cast<Eigen::Index>(j + 1)) = ma[j];
        Arma out(std::move(phi), std::move(g), variance);
        out.ar_ = ar;
        out.ma_ = ma;
        out.spelled_ = Spelling::coefficients;
        return out;
    }

    /// Complex poles and zeros must come with their conjugates, so that the coefficients are real.
    static Arma from_poles_zeros(const std::vector<std::complex<double>>& poles,
                                 const std::vector<std::complex<double>>& zeros, double variance) {
        Arma out = from_coefficients(negated_tail(expand(poles, "poles")),
                                     tail(expand(zeros, "zeros")), variance);
        out.poles_ = poles;
        out.zeros_ = zeros;
        out.spelled_ = Spelling::poles_zeros;
        return out;
    }

    std::string_view type() const override { return "arma"; }
    std::size_t state_size() const override { return static_cast<std::size_t>(phi_.rows()); }
    std::vector<std::string> state_names() const override {
        std::vector<std::string> names;
        for (Eigen::Index i = 0; i < phi_.rows(); ++i)
            names.push_back(std::string("x").append(std::to_string(i + 1)));
        return names;
    }
    void transition(double, MatrixRef phi, MatrixRef q) const override {
        phi = phi_;
        q = variance_ * g_ * g_.transpose();
    }
    Matrix noise_input(double) const override { return std::sqrt(variance_) * g_; }
    bool depends_on_dt() const override { return false; }
    bool stationary() const override { return true; }
    const Matrix& phi() const { return phi_; }
    const Vector& g() const { return g_; }

    Value::Table parameters() const override {
        Value::Table t = header();
        auto reals = [](const auto& xs) {
            Value::Array a;
            for (double x : xs) a.emplace_back(x);
            return Value(std::move(a));
        };
        auto complexes = [](const std::vector<std::complex<double>>& xs) {
            Value::Array a;
            for (const auto& x : xs) {
                if (x.imag() == 0.0)
                    a.emplace_back(x.real());
                else
                    a.emplace_back(Value::Array{Value(x.real()), Value(x.imag())});
            }
            return Value(std::move(a));
        };
        switch (spelled_) {
        case Spelling::coefficients:
            t.emplace_back("ar", reals(ar_));
            t.emplace_back("ma", reals(ma_));
            break;
        case Spelling::poles_zeros:
            t.emplace_back("poles", complexes(poles_));
            t.emplace_back("zeros", complexes(zeros_));
            break;
        case Spelling::matrices: {
            Value::Array rows;
            for (Eigen::Index i = 0; i < phi_.rows(); ++i) {
                Value::Array row;
                for (Eigen::Index j = 0; j < phi_.cols(); ++j) row.emplace_back(phi_(i, j));
                rows.emplace_back(std::move(row));
            }
            t.emplace_back("phi", Value(std::move(rows)));
            t.emplace_back("g", reals(g_));
            break;
        }
        }
        t.emplace_back("variance", Value(variance_));
        append_initial(t);
        return t;
    }

private:
    enum class Spelling { matrices, coefficients, poles_zeros };

    /// Coefficients c_0..c_n of prod(1 - r_i z^-1) (c_0 = 1), after adding missing conjugates.
    static std::vector<double> expand(const std::vector<std::complex<double>>& roots,
                                      const char* what) {
        std::vector<std::complex<double>> all;
        for (const auto& r : roots) {
            all.push_back(r);
            if (r.imag() != 0.0) all.push_back(std::conj(r));
        }
        std::vector<std::complex<double>> c{1.0};
        for (const auto& r : all) {
            c.push_back(0.0);
            for (std::size_t i = c.size() - 1; i > 0; --i) c[i] -= r * c[i - 1];
        }
        std::vector<double> out;
        for (const auto& x : c) {
            if (std::abs(x.imag()) > 1e-12 * std::max(1.0, std::abs(x)))
                throw ConfigError(std::string("ARMA ") + what + " give complex coefficients");
            out.push_back(x.real());
        }
        return out;
    }
    static std::vector<double> tail(std::vector<double> c) { return {c.begin() + 1, c.end()}; }
    static std::vector<double> negated_tail(std::vector<double> c) {
        std::vector<double> out = tail(std::move(c));
        for (double& x : out) x = -x;
        return out;
    }

    Matrix phi_;
    Vector g_;
    double variance_;
    Spelling spelled_ = Spelling::matrices;
    std::vector<double> ar_, ma_;
    std::vector<std::complex<double>> poles_, zeros_;
};

} // namespace sensorflow::estimation
