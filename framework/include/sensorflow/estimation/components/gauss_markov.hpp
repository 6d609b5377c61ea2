// First-order Gauss-Markov (exponentially correlated) process, in two forms.
//
// Paper form (section 3.2.1), implemented literally:
//     x_{k+1} = e^{-alpha} x_k + alpha * sqrt(1 - e^{-2 alpha}) * w_k,   var w_k = w_variance (1)
// so Phi = e^{-alpha}, Q = alpha^2 (1 - e^{-2 alpha}) w_variance, stationary variance
// alpha^2 w_variance. alpha is per step (the paper calls it a correlation time; it acts as the
// inverse correlation time in samples), dt is ignored.
//
// Physical form: correlation time tau (s) and stationary standard deviation sigma:
//     Phi = e^{-dt/tau},  Q = sigma^2 (1 - e^{-2 dt/tau}).
#pragma once

#include "sensorflow/estimation/component.hpp"

namespace sensorflow::estimation {

class GaussMarkov : public ComponentBase<GaussMarkov> {
public:
    static GaussMarkov paper(double alpha, double w_variance = 1.0) {
        if (!(alpha > 0.0) || !std::isfinite(alpha))
            throw ConfigError("gauss_markov alpha must be a finite number > 0");
        if (!(w_variance >= 0.0) || !std::isfinite(w_variance))
            throw ConfigError("gauss_markov w_variance must be a finite number >= 0");
        return GaussMarkov(alpha, w_variance, true);
    }
    static GaussMarkov physical(double tau_s, double sigma) {
        if (!(tau_s > 0.0) || !std::isfinite(tau_s))
            throw ConfigError("gauss_markov tau_s must be a finite number > 0");
        if (!(sigma >= 0.0) || !std::isfinite(sigma))
            throw ConfigError("gauss_markov sigma must be a finite number >= 0");
        return GaussMarkov(tau_s, sigma, false);
    }

    std::string_view type() const override { return "gauss_markov"; }
    std::size_t state_size() const override { return 1; }
    std::vector<std::string> state_names() const override { return {"value"}; }
    void transition(double dt, MatrixRef phi, MatrixRef q) const override {
        if (paper_) {
            const double alpha = a_;
            phi(0, 0) = std::exp(-alpha);
            q(0, 0) = alpha * alpha * (1.0 - std::exp(-2.0 * alpha)) * b_;
        } else {
            phi(0, 0) = std::exp(-dt / a_);
            q(0, 0) = b_ * b_ * -std::expm1(-2.0 * dt / a_);
        }
    }
    Matrix noise_input(double dt) const override {
        if (!paper_) return Component::noise_input(dt);
        return Matrix::Constant(1, 1, a_ * std::sqrt((1.0 - std::exp(-2.0 * a_)) * b_));
    }
    bool depends_on_dt() const override { return !paper_; }
    bool stationary() const override { return true; }
    Value::Table parameters() const override {
        Value::Table t = header();
        if (paper_) {
            t.emplace_back("alpha", Value(a_));
            if (b_ != 1.0) t.emplace_back("w_variance", Value(b_));
        } else {
            t.emplace_back("tau_s", Value(a_));
            t.emplace_back("sigma", Value(b_));
        }
        append_initial(t);
        return t;
    }

private:
    GaussMarkov(double a, double b, bool paper)
        : a_(a)
        , b_(b)
        , paper_(paper) {}
    double a_; ///< alpha (paper) or tau_s (physical)
    double b_; ///< w_variance (paper) or sigma (physical)
    bool paper_;
};

} // namespace sensorflow::estimation
