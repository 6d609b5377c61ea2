// A polynomial trend of order m with unknown coefficients: states are the value and its first m
// time derivatives (value, slope, curvature, ...), Phi_ij = dt^(j-i) / (j-i)!. The paper's ramp
// (section 3.2.2) is order 1 with no process noise. Optional white noise of density q drives the
// highest derivative; its exact Q_ij = q dt^(2m+1-i-j) / ((2m+1-i-j) (m-i)! (m-j)!).
// `per_sample` counts time in samples (dt = 1), the paper's convention, so the slope is per sample.
#pragma once

#include "sensorflow/estimation/component.hpp"

namespace sensorflow::estimation {

class PolynomialTrend : public ComponentBase<PolynomialTrend> {
public:
    explicit PolynomialTrend(int order, double q = 0.0, bool per_sample = false)
        : order_(order)
        , q_(q)
        , per_sample_(per_sample) {
        if (order < 0 || order > 8) throw ConfigError("polynomial order must be within 0..8");
        if (!(q >= 0.0) || !std::isfinite(q))
            throw ConfigError("polynomial trend noise density q must be a finite number >= 0");
    }
    /// The paper's ramp: value and slope.
    static PolynomialTrend ramp(double q = 0.0, bool per_sample = false) {
        PolynomialTrend p(1, q, per_sample);
        p.spelled_as_ramp_ = true;
        return p;
    }

    std::string_view type() const override { return spelled_as_ramp_ ? "ramp" : "polynomial"; }
    int order() const { return order_; }
    std::size_t state_size() const override { return static_cast<std::size_t>(order_) + 1; }
    std::vector<std::string> state_names() const override {
        static const char* const known[] = {"value", "slope", "curvature"};
        std::vector<std::string> names;
        for (int i = 0; i <= order_; ++i)
            names.push_back(i < 3 ? std::string(known[i])
                                  : std::string("derivative").append(std::to_string(i)));
        return names;
    }
    void transition(double dt, MatrixRef phi, MatrixRef q) const override {
        const double h = per_sample_ ? 1.0 : dt;
        const int m = order_;
        phi.setZero();
        for (int i = 0; i <= m; ++i)
            for (int j = i; j <= m; ++j) phi(i, j) = std::pow(h, j - i) / factorial(j - i);
        for (int i = 0; i <= m; ++i)
            for (int j = 0; j <= m; ++j) {
                const int p = 2 * m + 1 - i - j;
                q(i, j) = q_ * std::pow(h, p) / (p * factorial(m - i) * factorial(m - j));
            }
    }
    bool depends_on_dt() const override { return !per_sample_; }
    Value::Table parameters() const override {
        Value::Table t = header();
        if (!spelled_as_ramp_) t.emplace_back("order", Value(order_));
        if (q_ != 0.0) t.emplace_back("q", Value(q_));
        if (per_sample_) t.emplace_back("per_sample", Value(true));
        append_initial(t);
        return t;
    }

private:
    static double factorial(int n) {
        double f = 1.0;
        for (int i = 2; i <= n; ++i) f *= i;
        return f;
    }
    int order_;
    double q_;
    bool per_sample_;
    bool spelled_as_ramp_ = false;
};

} // namespace sensorflow::estimation
