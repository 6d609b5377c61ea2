// Raw discrete matrices for full control: x_{k+1} = Phi x_k + w_k (cov Q), output h x_k.
// dt is ignored: the matrices are per step.
#pragma once

#include "sensorflow/estimation/component.hpp"
#include "sensorflow/estimation/components/matrix_values.hpp"

namespace sensorflow::estimation {

class RawStateSpace : public ComponentBase<RawStateSpace> {
public:
    RawStateSpace(Matrix phi, Matrix q, RowVector h, std::vector<std::string> names = {})
        : phi_(std::move(phi))
        , q_(std::move(q))
        , h_(std::move(h))
        , names_(std::move(names)) {
        const auto n = phi_.rows();
        if (n == 0 || phi_.cols() != n)
            throw ConfigError("raw phi must be a non-empty square matrix, it is " +
                              std::to_string(phi_.rows()) + "x" + std::to_string(phi_.cols()));
        if (q_.rows() != n || q_.cols() != n)
            throw ConfigError("raw q must be " + std::to_string(n) + "x" + std::to_string(n) +
                              " like phi, it is " + std::to_string(q_.rows()) + "x" +
                              std::to_string(q_.cols()));
        if (h_.size() != n)
            throw ConfigError("raw h must have " + std::to_string(n) +
                              " entries (one per state), it has " + std::to_string(h_.size()));
        if (!phi_.allFinite() || !h_.allFinite()) throw ConfigError("raw phi and h must be finite");
        require_psd(q_, "raw q");
        if (names_.empty())
            for (Eigen::Index i = 0; i < n; ++i)
                names_.push_back(std::string("x").append(std::to_string(i + 1)));
        if (names_.size() != static_cast<std::size_t>(n))
            throw ConfigError("raw states lists " + std::to_string(names_.size()) +
                              " names, phi has " + std::to_string(n) + " states");
    }
    std::string_view type() const override { return "raw"; }
    std::size_t state_size() const override { return static_cast<std::size_t>(phi_.rows()); }
    std::vector<std::string> state_names() const override { return names_; }
    void transition(double, MatrixRef phi, MatrixRef q) const override {
        phi = phi_;
        q = q_;
    }
    void output_row(double, RowRef h) const override { h = h_; }
    bool depends_on_dt() const override { return false; }
    Value::Table parameters() const override {
        Value::Table t = header();
        t.emplace_back("phi", matrix_value(phi_));
        t.emplace_back("q", matrix_value(q_));
        t.emplace_back("h", vector_value(h_.transpose()));
        Value::Array names;
        for (const auto& s : names_) names.emplace_back(s);
        t.emplace_back("states", Value(std::move(names)));
        append_initial(t);
        return t;
    }

private:
    Matrix phi_, q_;
    RowVector h_;
    std::vector<std::string> names_;
};

} // namespace sensorflow::estimation
