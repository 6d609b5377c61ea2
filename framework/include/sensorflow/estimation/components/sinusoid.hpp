// A sinusoid of known frequency with slowly varying amplitudes (paper figure 3).
//  - unknown phase: states (sin, cos), H(t) = [sin(2 pi f t), cos(2 pi f t)];
//  - known phase:   one amplitude, H(t) = sin(2 pi f t + phase).
// The amplitudes are random walks (var per step, or density q so var = q dt) or, with neither
// given, random constants.
#pragma once

#include "sensorflow/estimation/component.hpp"

#include <numbers>
#include <optional>

namespace sensorflow::estimation {

struct SinusoidAmplitudeNoise {
    double strength = 0.0;
    bool continuous = false; ///< strength is a density q (var = q dt), else a per-step variance
};

class Sinusoid : public ComponentBase<Sinusoid> {
public:
    using AmplitudeNoise = SinusoidAmplitudeNoise;

    explicit Sinusoid(double frequency_hz, AmplitudeNoise noise = {},
                      std::optional<double> phase_rad = std::nullopt)
        : frequency_hz_(frequency_hz)
        , noise_(noise)
        , phase_rad_(phase_rad) {
        if (!std::isfinite(frequency_hz) || frequency_hz < 0.0)
            throw ConfigError("sinusoid frequency_hz must be a finite number >= 0");
        if (!(noise.strength >= 0.0) || !std::isfinite(noise.strength))
            throw ConfigError("sinusoid amplitude noise must be a finite number >= 0");
        if (phase_rad && !std::isfinite(*phase_rad))
            throw ConfigError("sinusoid phase_rad must be finite");
    }

    std::string_view type() const override { return "sinusoid"; }
    std::size_t state_size() const override { return phase_rad_ ? 1 : 2; }
    std::vector<std::string> state_names() const override {
        if (phase_rad_) return {"amplitude"};
        return {"sin", "cos"};
    }
    void transition(double dt, MatrixRef phi, MatrixRef q) const override {
        const double v = noise_.continuous ? noise_.strength * dt : noise_.strength;
        phi.setIdentity();
        q = v * Matrix::Identity(phi.rows(), phi.cols());
    }
    void output_row(double t, RowRef h) const override {
        const double angle = 2.0 * std::numbers::pi * frequency_hz_ * t;
        if (phase_rad_) {
            h(0) = std::sin(angle + *phase_rad_);
        } else {
            h(0) = std::sin(angle);
            h(1) = std::cos(angle);
        }
    }
    bool time_varying_output() const override { return true; }
    bool depends_on_dt() const override { return noise_.continuous; }
    Value::Table parameters() const override {
        Value::Table t = header();
        t.emplace_back("frequency_hz", Value(frequency_hz_));
        if (phase_rad_) t.emplace_back("phase_rad", Value(*phase_rad_));
        if (noise_.strength != 0.0)
            t.emplace_back(noise_.continuous ? "q" : "variance_per_step", Value(noise_.strength));
        append_initial(t);
        return t;
    }

private:
    double frequency_hz_;
    AmplitudeNoise noise_;
    std::optional<double> phase_rad_;
};

} // namespace sensorflow::estimation
