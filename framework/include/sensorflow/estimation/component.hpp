// One term of a structural state-space model: a few states, their transition and process noise for
// a sample period dt, their contribution to the measurement (an H row), and their initial mean and
// covariance. A Model is a sum of named components (paper section 3.2: the state vector is composed
// of the variables of the signal and noise models).
#pragma once

#include "sensorflow/estimation/linalg.hpp"
#include "sensorflow/value.hpp"

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sensorflow::estimation {

/// What the user states about a component's initial state. Anything left unset is derived:
/// the mean defaults to zero; the covariance to the stationary covariance for a stationary
/// component, or to `variance` (else the model's default initial variance) times identity.
struct InitialState {
    std::optional<Vector> mean;
    std::optional<double> variance;
    std::optional<Matrix> covariance;
};

class Component {
public:
    virtual ~Component() = default;

    /// The `type` name used in model files ("gauss_markov").
    virtual std::string_view type() const = 0;
    virtual std::unique_ptr<Component> clone() const = 0;

    virtual std::size_t state_size() const = 0;
    /// Local names of the states ("value", "slope"); the model prefixes the component's name.
    virtual std::vector<std::string> state_names() const = 0;

    /// Writes this component's (state_size x state_size) blocks of Phi and Q for period dt.
    virtual void transition(double dt, MatrixRef phi, MatrixRef q) const = 0;
    /// Writes this component's part of an H row at time t (seconds).
    virtual void output_row(double /*t*/, RowRef h) const {
        h.setZero();
        if (h.size() > 0) h(0) = 1.0;
    }
    virtual bool time_varying_output() const { return false; }
    /// False for the paper's per-step forms, whose matrices ignore dt.
    virtual bool depends_on_dt() const { return true; }
    /// A stationary component gets its stationary covariance as P0 by default.
    virtual bool stationary() const { return false; }
    /// White measurement noise variance (only the white-noise component has one).
    virtual double measurement_variance() const { return 0.0; }

    /// Noise input G with Q = G G' (the paper's form where it states one; a square root of Q
    /// otherwise). Informational: filters and simulators use Q itself.
    virtual Matrix noise_input(double dt) const {
        const auto n = static_cast<Eigen::Index>(state_size());
        Matrix phi(n, n), q(n, n);
        transition(dt, phi, q);
        return psd_square_root(q);
    }

    /// The component's parameters as a model-file table (`type`, `name`, physical parameters).
    virtual Value::Table parameters() const = 0;

    Vector initial_mean() const {
        if (initial_.mean) return *initial_.mean;
        return Vector::Zero(static_cast<Eigen::Index>(state_size()));
    }
    Matrix initial_covariance(double dt, double default_variance) const {
        const auto n = static_cast<Eigen::Index>(state_size());
        if (initial_.covariance) return *initial_.covariance;
        if (initial_.variance) return *initial_.variance * Matrix::Identity(n, n);
        if (stationary()) {
            Matrix phi(n, n), q(n, n);
            transition(dt, phi, q);
            const double radius = spectral_radius(phi);
            if (!(radius < 1.0))
                throw ConfigError("component '" + name_ + "' (" + std::string(type()) +
                                      ") is not stationary: its transition has an eigenvalue of "
                                      "modulus " +
                                      std::to_string(radius) +
                                      ", so it has no stationary covariance to start from",
                                  where_,
                                  "make the AR part stationary (all poles inside the unit circle) "
                                  "or set initial_variance / initial_covariance");
            return solve_discrete_lyapunov(phi, q);
        }
        return default_variance * Matrix::Identity(n, n);
    }

    const std::string& name() const { return name_; }
    void set_name(std::string name) { name_ = std::move(name); }
    const InitialState& initial() const { return initial_; }
    /// Sets the initial state; the sizes are checked against state_size().
    void set_initial(InitialState initial) {
        const auto n = static_cast<Eigen::Index>(state_size());
        if (initial.mean && initial.mean->size() != n)
            throw ConfigError("initial mean of '" + name_ + "' has " +
                                  std::to_string(initial.mean->size()) +
                                  " entries, the component has " + std::to_string(n) + " states",
                              where_);
        if (initial.covariance) {
            if (initial.covariance->rows() != n || initial.covariance->cols() != n)
                throw ConfigError("initial covariance of '" + name_ + "' must be " +
                                      std::to_string(n) + "x" + std::to_string(n),
                                  where_);
            require_psd(*initial.covariance, "initial covariance of '" + name_ + "'", where_);
        }
        if (initial.variance && !(*initial.variance >= 0.0))
            throw ConfigError("initial variance of '" + name_ + "' must be >= 0", where_);
        initial_ = std::move(initial);
    }
    /// Where the component was written in a model file (for messages found later).
    const SourceLocation& where() const { return where_; }
    void set_where(SourceLocation where) { where_ = std::move(where); }

protected:
    Component() = default;
    Component(const Component&) = default;
    Component& operator=(const Component&) = default;

    /// Adds the initial-state keys to a parameter table (shared by all to_toml writers).
    void append_initial(Value::Table& table) const {
        if (initial_.mean) {
            Value::Array a;
            for (double v : *initial_.mean) a.emplace_back(v);
            table.emplace_back("initial", Value(std::move(a)));
        }
        if (initial_.variance) table.emplace_back("initial_variance", Value(*initial_.variance));
        if (initial_.covariance) {
            Value::Array rows;
            for (Eigen::Index i = 0; i < initial_.covariance->rows(); ++i) {
                Value::Array row;
                for (Eigen::Index j = 0; j < initial_.covariance->cols(); ++j)
                    row.emplace_back((*initial_.covariance)(i, j));
                rows.emplace_back(std::move(row));
            }
            table.emplace_back("initial_covariance", Value(std::move(rows)));
        }
    }
    Value::Table header() const {
        Value::Table t;
        t.emplace_back("type", Value(std::string(type())));
        t.emplace_back("name", Value(name_));
        return t;
    }

private:
    std::string name_;
    InitialState initial_;
    SourceLocation where_;
};

/// Adds the shared bits: the name, then the clone through the copy constructor.
template <class Derived>
class ComponentBase : public Component {
public:
    std::unique_ptr<Component> clone() const override {
        return std::make_unique<Derived>(static_cast<const Derived&>(*this));
    }
};

} // namespace sensorflow::estimation
