// Phi and Q of a model for the last few sample periods. Irregular streams ask per step; a stream
// that alternates between a few periods (dropped samples, two clocks) must not recompute, and a
// matrix exponential per step would dominate the filter's cost.
#pragma once

#include "sensorflow/estimation/model.hpp"

#include <cmath>
#include <vector>

namespace sensorflow::estimation {

class DiscretizationCache {
public:
    struct Entry {
        double dt = 0.0;
        Matrix phi;
        Matrix q;
    };

    explicit DiscretizationCache(const Model& model, std::size_t capacity = 4)
        : model_(&model)
        , entries_(std::max<std::size_t>(capacity, 1)) {}

    /// Phi and Q for period dt. The reference stays valid until the next call.
    ///
    /// Periods within a relative 1e-9 of a cached one share its matrices: timestamps written in
    /// decimal or accumulated in floating point make the "same" period differ in its last bits
    /// (0.01 s steps come out as 0.0099999999999997868 and 0.010000000000000009), and an exact
    /// match would then discretize at every step. The matrices' relative error from this is of
    /// the order of 1e-9 dt / (the model's shortest time constant).
    const Entry& get(double dt) {
        for (std::size_t i = 0; i < used_; ++i)
            if (std::abs(entries_[i].dt - dt) <= same_period * dt) return entries_[i];
        Entry& e = entries_[next_];
        next_ = (next_ + 1) % entries_.size();
        used_ = std::min(used_ + 1, entries_.size());
        const auto n = static_cast<Eigen::Index>(model_->state_size());
        e.dt = dt;
        e.phi.resize(n, n);
        e.q.resize(n, n);
        model_->transition(dt, e.phi, e.q);
        ++computations_;
        return e;
    }
    /// How many times the model was discretized (for tests and diagnostics).
    std::size_t computations() const { return computations_; }

    static constexpr double same_period = 1e-9;

private:
    const Model* model_;
    std::vector<Entry> entries_;
    std::size_t used_ = 0;
    std::size_t next_ = 0;
    std::size_t computations_ = 0;
};

} // namespace sensorflow::estimation
