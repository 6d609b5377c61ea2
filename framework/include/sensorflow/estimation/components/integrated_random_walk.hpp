// Integrated random walk (white noise integrated twice), the paper's model of the gyro's unbounded
// offset trend (section 5). States: value, rate.
//   paper form:      Phi = [[1, 1], [0, 1]], G = [0, sigma]'  (per step, dt ignored)
//   continuous form: Phi = [[1, dt], [0, 1]], Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]]
//                    (exact discretization of a rate driven by white noise of density q)
#pragma once

#include "sensorflow/estimation/component.hpp"

namespace sensorflow::estimation {

class IntegratedRandomWalk : public ComponentBase<IntegratedRandomWalk> {
public:
    /// The paper's per-step form; sigma is the standard deviation of the rate's increment.
    static IntegratedRandomWalk paper(double sigma) { return IntegratedRandomWalk(sigma, false); }
    /// The exact continuous form; q is the density of the white noise driving the rate.
    static IntegratedRandomWalk continuous(double q) { return IntegratedRandomWalk(q, true); }

    std::string_view type() const override { return "integrated_random_walk"; }
    std::size_t state_size() const override { return 2; }
    std::vector<std::string> state_names() const override { return {"value", "rate"}; }
    void transition(double dt, MatrixRef phi, MatrixRef q) const override {
        if (continuous_) {
            phi << 1.0, dt, 0.0, 1.0;
            const double dt2 = dt * dt;
            q << strength_ * dt2 * dt / 3.0, strength_ * dt2 / 2.0, strength_ * dt2 / 2.0,
                strength_ * dt;
        } else {
            phi << 1.0, 1.0, 0.0, 1.0;
            q << 0.0, 0.0, 0.0, strength_ * strength_;
        }
    }
    Matrix noise_input(double dt) const override {
        if (continuous_) return Component::noise_input(dt);
        Matrix g(2, 1);
        g << 0.0, strength_;
        return g;
    }
    bool depends_on_dt() const override { return continuous_; }
    Value::Table parameters() const override {
        Value::Table t = header();
        t.emplace_back(continuous_ ? "q" : "sigma", Value(strength_));
        append_initial(t);
        return t;
    }

private:
    IntegratedRandomWalk(double strength, bool continuous)
        : strength_(strength)
        , continuous_(continuous) {
        if (!(strength >= 0.0) || !std::isfinite(strength))
            throw ConfigError("integrated random walk noise must be a finite number >= 0");
    }
    double strength_;
    bool continuous_;
};

} // namespace sensorflow::estimation
