// Noise-free test signals: constant, step, ramp, sine.
#pragma once

#include "simulated_source.hpp"

#include <numbers>

namespace sensorflow::sources {

class Constant final : public SimulatedSource {
public:
    static BlockSpec spec() {
        return simulator_spec("constant", "A constant signal.")
            .param(ParamSpec::real("value", "the constant").default_to(0.0));
    }

private:
    void configure(const Parameters& p) override { value_ = p.real("value"); }
    void generate(std::span<double> out, std::uint64_t) override {
        const double value = value_; // a local: the stores could alias the member
        for (double& v : out) v = value;
    }
    double value_ = 0.0;
};

class Step final : public SimulatedSource {
public:
    static BlockSpec spec() {
        return simulator_spec("step", "A step: `before` until time at_s, then `after`.")
            .param(ParamSpec::real("before", "value before the step").default_to(0.0))
            .param(ParamSpec::real("after", "value from the step on").default_to(1.0))
            .param(ParamSpec::real("at_s", "time of the step")
                       .in_unit("s")
                       .default_to(0.0)
                       .at_least(0));
    }

private:
    void configure(const Parameters& p) override {
        before_ = p.real("before");
        after_ = p.real("after");
        // The first sample at or after at_s takes the new value.
        step_index_ = static_cast<std::uint64_t>(std::ceil(p.real("at_s") * sample_rate() - 1e-9));
    }
    void generate(std::span<double> out, std::uint64_t first) override {
        for (std::size_t i = 0; i < out.size(); ++i)
            out[i] = first + i < step_index_ ? before_ : after_;
    }
    double before_ = 0.0, after_ = 1.0;
    std::uint64_t step_index_ = 0;
};

class Ramp final : public SimulatedSource {
public:
    static BlockSpec spec() {
        return simulator_spec("ramp", "A ramp: start_value + slope t.")
            .param(
                ParamSpec::real("slope", "rate of change, signal unit per second").default_to(1.0))
            .param(ParamSpec::real("start_value", "value at t = 0").default_to(0.0));
    }

private:
    void configure(const Parameters& p) override {
        slope_ = p.real("slope");
        start_ = p.real("start_value");
    }
    void generate(std::span<double> out, std::uint64_t first) override {
        for (std::size_t i = 0; i < out.size(); ++i) out[i] = start_ + slope_ * time_of(first + i);
    }
    double slope_ = 1.0, start_ = 0.0;
};

class Sine final : public SimulatedSource {
public:
    static BlockSpec spec() {
        return simulator_spec("sine", "A sine: offset + amplitude sin(2 pi f t + phase).")
            .param(ParamSpec::real("amplitude", "peak amplitude").default_to(1.0))
            .param(ParamSpec::real("frequency_hz", "frequency")
                       .in_unit("Hz")
                       .default_to(1.0)
                       .at_least(0))
            .param(ParamSpec::real("phase_rad", "phase at t = 0").in_unit("rad").default_to(0.0))
            .param(ParamSpec::real("offset", "constant added").default_to(0.0));
    }

private:
    void configure(const Parameters& p) override {
        amplitude_ = p.real("amplitude");
        omega_ = 2 * std::numbers::pi * p.real("frequency_hz");
        phase_ = p.real("phase_rad");
        offset_ = p.real("offset");
        if (p.real("frequency_hz") >= sample_rate() / 2)
            p.fail("frequency_hz", "at or above the Nyquist frequency (" +
                                       detail::format_real(sample_rate() / 2) +
                                       " Hz): it would alias");
    }
    void generate(std::span<double> out, std::uint64_t first) override {
        for (std::size_t i = 0; i < out.size(); ++i)
            out[i] = offset_ + amplitude_ * std::sin(omega_ * time_of(first + i) + phase_);
    }
    double amplitude_ = 1.0, omega_ = 0.0, phase_ = 0.0, offset_ = 0.0;
};

class WhiteNoise final : public SimulatedSource {
public:
    static BlockSpec spec() {
        return simulator_spec("white_noise", "Gaussian white noise, seeded.")
            .param(ParamSpec::real("mean", "mean").default_to(0.0))
            .param(ParamSpec::real("std_dev", "standard deviation of each sample")
                       .default_to(1.0)
                       .at_least(0));
    }

private:
    void configure(const Parameters& p) override {
        mean_ = p.real("mean");
        sigma_ = p.real("std_dev");
    }
    void generate(std::span<double> out, std::uint64_t) override {
        for (double& v : out) v = mean_ + sigma_ * normal_(rng());
    }
    double mean_ = 0.0, sigma_ = 1.0;
    std::normal_distribution<double> normal_{0.0, 1.0};
};

} // namespace sensorflow::sources
