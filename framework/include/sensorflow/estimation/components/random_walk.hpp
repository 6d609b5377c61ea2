// A random walk x_{k+1} = x_k + w_k, stated either per step (var w = variance_per_step, the paper's
// form for the sine amplitudes of figure 3) or by a continuous noise density q (var w = q dt, the
// form an Allan-deviation fit gives: rate random walk, say).
#pragma once

#include "sensorflow/estimation/component.hpp"

namespace sensorflow::estimation {

class RandomWalk : public ComponentBase<RandomWalk> {
public:
    /// var w_k = variance, whatever dt.
    static RandomWalk per_step(double variance) { return RandomWalk(variance, false); }
    /// var w_k = q dt; q in unit^2/s.
    static RandomWalk density(double q) { return RandomWalk(q, true); }

    std::string_view type() const override { return "random_walk"; }
    std::size_t state_size() const override { return 1; }
    std::vector<std::string> state_names() const override { return {"value"}; }
    void transition(double dt, MatrixRef phi, MatrixRef q) const override {
        phi(0, 0) = 1.0;
        q(0, 0) = continuous_ ? strength_ * dt : strength_;
    }
    bool depends_on_dt() const override { return continuous_; }
    Value::Table parameters() const override {
        Value::Table t = header();
        t.emplace_back(continuous_ ? "q" : "variance_per_step", Value(strength_));
        append_initial(t);
        return t;
    }

private:
    RandomWalk(double strength, bool continuous)
        : strength_(strength)
        , continuous_(continuous) {
        if (!(strength >= 0.0) || !std::isfinite(strength))
            throw ConfigError("random walk noise strength must be a finite number >= 0");
    }
    double strength_;
    bool continuous_;
};

} // namespace sensorflow::estimation
