// A continuous-time linear model dx = F x dt + L dbeta (E[dbeta dbeta'] = Qc dt), output h x,
// discretized exactly for each sample period by Van Loan's method. For models without a closed
// form.
#pragma once

#include "sensorflow/estimation/component.hpp"
#include "sensorflow/estimation/components/matrix_values.hpp"

namespace sensorflow::estimation {

class ContinuousStateSpace : public ComponentBase<ContinuousStateSpace> {
public:
    ContinuousStateSpace(Matrix f, Matrix l, Matrix qc, RowVector h, bool stationary = false)
        : f_(std::move(f))
        , l_(std::move(l))
        , qc_(std::move(qc))
        , h_(std::move(h))
        , stationary_(stationary) {
        const auto n = f_.rows();
        if (n == 0 || f_.cols() != n)
            throw ConfigError("continuous f must be a non-empty square matrix, it is " +
                              std::to_string(f_.rows()) + "x" + std::to_string(f_.cols()));
        if (l_.rows() != n)
            throw ConfigError("continuous l must have " + std::to_string(n) + " rows, it has " +
                              std::to_string(l_.rows()));
        if (qc_.rows() != l_.cols() || qc_.cols() != l_.cols())
            throw ConfigError("continuous qc must be " + std::to_string(l_.cols()) + "x" +
                              std::to_string(l_.cols()) + " (one row per column of l)");
        if (h_.size() != n)
            throw ConfigError("continuous h must have " + std::to_string(n) + " entries");
        if (!f_.allFinite() || !l_.allFinite() || !h_.allFinite())
            throw ConfigError("continuous f, l and h must be finite");
        require_psd(qc_, "continuous qc");
    }
    std::string_view type() const override { return "continuous"; }
    std::size_t state_size() const override { return static_cast<std::size_t>(f_.rows()); }
    std::vector<std::string> state_names() const override {
        std::vector<std::string> names;
        for (Eigen::Index i = 0; i < f_.rows(); ++i)
            names.push_back(std::string("x").append(std::to_string(i + 1)));
        return names;
    }
    void transition(double dt, MatrixRef phi, MatrixRef q) const override {
        const Discretization d = van_loan(f_, l_, qc_, dt);
        phi = d.phi;
        q = d.q;
    }
    void output_row(double, RowRef h) const override { h = h_; }
    bool stationary() const override { return stationary_; }
    Value::Table parameters() const override {
        Value::Table t = header();
        t.emplace_back("f", matrix_value(f_));
        t.emplace_back("l", matrix_value(l_));
        t.emplace_back("qc", matrix_value(qc_));
        t.emplace_back("h", vector_value(h_.transpose()));
        if (stationary_) t.emplace_back("stationary", Value(true));
        append_initial(t);
        return t;
    }

private:
    Matrix f_, l_, qc_;
    RowVector h_;
    bool stationary_;
};

} // namespace sensorflow::estimation
