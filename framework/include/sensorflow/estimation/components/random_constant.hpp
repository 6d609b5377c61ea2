// A random constant: x_{k+1} = x_k, no process noise; an unknown offset or amplitude whose initial
// variance says how unsure we are of it.
#pragma once

#include "sensorflow/estimation/component.hpp"

namespace sensorflow::estimation {

class RandomConstant : public ComponentBase<RandomConstant> {
public:
    std::string_view type() const override { return "random_constant"; }
    std::size_t state_size() const override { return 1; }
    std::vector<std::string> state_names() const override { return {"value"}; }
    void transition(double, MatrixRef phi, MatrixRef q) const override {
        phi(0, 0) = 1.0;
        q(0, 0) = 0.0;
    }
    bool depends_on_dt() const override { return false; }
    Value::Table parameters() const override {
        Value::Table t = header();
        append_initial(t);
        return t;
    }
};

} // namespace sensorflow::estimation
