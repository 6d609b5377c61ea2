// White measurement noise: no state, it adds its variance to R (paper section 3.2.1: "the
// measurement noise is assumed white ... no additional state variable is needed").
#pragma once

#include "sensorflow/estimation/component.hpp"

namespace sensorflow::estimation {

class WhiteNoise : public ComponentBase<WhiteNoise> {
public:
    /// `variance` in (measurement unit)^2 per sample.
    explicit WhiteNoise(double variance)
        : variance_(variance) {
        if (!(variance >= 0.0) || !std::isfinite(variance))
            throw ConfigError("white noise variance must be a finite number >= 0");
    }
    std::string_view type() const override { return "white"; }
    std::size_t state_size() const override { return 0; }
    std::vector<std::string> state_names() const override { return {}; }
    void transition(double, MatrixRef, MatrixRef) const override {}
    void output_row(double, RowRef) const override {}
    bool depends_on_dt() const override { return false; }
    double measurement_variance() const override { return variance_; }
    Value::Table parameters() const override {
        Value::Table t = header();
        t.emplace_back("variance", Value(variance_));
        return t;
    }

private:
    double variance_;
};

} // namespace sensorflow::estimation
