// Simulator sources that draw a state-space model in the syntax of docs/models.md (the one the
// estimator blocks read) through sensorflow::estimation::Simulator: exactly the filter's Phi, Q,
// H and R for the stream's sample period, std::mt19937_64 + std::normal_distribution, seeded.
// Samples are drawn one after another whatever the chunk size, so the output is bit-identical
// for any chunk size and the same seed.
//
//   model_source             any model: model = { noise = [ ... ], signal = [ ... ] }
//   random_walk              one `random_walk` component (q density or per-step variance)
//   gauss_markov             one `gauss_markov` component (tau_s + sigma, or the paper's alpha)
//   integrated_random_walk   one `integrated_random_walk` component (paper sigma, or q density)
//   arma                     one `arma` component (ar/ma, poles/zeros, or the paper's phi + g)
//
// The one-component blocks forward their parameters unchanged to the component parser, so their
// meaning (and their error messages, at the parameter's line) is the one docs/models.md gives.
#pragma once

#include <sensorflow/estimation/model_toml.hpp>
#include <sensorflow/estimation/simulator.hpp>
#include <sensorflow/sdk.hpp>
#include <sensorflow/simulated_recording.hpp>

#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace sensorflow::simulators {

/// Parameters every simulator here takes (the SDK's, at 10 Hz by default).
inline BlockSpec simulator_spec(std::string type, std::string doc) {
    return sensorflow::simulator_spec(std::move(type), std::move(doc),
                                      "simulated measurement z_k = H x_k + v_k", 10.0);
}

class ModelSimulatorBase : public Block {
public:
    void start(StartContext& ctx) final {
        const Parameters& p = ctx.params();
        const SimulatedRecording recording = start_simulated_recording(ctx);
        const double rate = recording.sample_rate_hz;
        length_ = recording.length;
        const estimation::Model model = estimation::model_from_value(model_value(p));
        if (model.measurement_size() != 1)
            throw ConfigError("a simulator source has one output, but the model has " +
                                  std::to_string(model.measurement_size()) + " channels",
                              p.block_location(), "simulate one channel per source block");
        // Validates Q, R and P0 for this dt (ConfigError at the offending component).
        simulator_.emplace(model, 1.0 / rate, static_cast<std::uint64_t>(p.integer("seed")));
        states_ = model.state_size();
    }

    void process(ProcessContext& ctx) final {
        const std::span<double> out = ctx.out(0);
        const std::uint64_t first = ctx.out_position(0);
        const auto n =
            static_cast<std::size_t>(std::min<std::uint64_t>(out.size(), length_ - first));
        simulator_->run(out.first(n));
        for (std::size_t i = 0; i < n; ++i)
            if (!std::isfinite(out[i]))
                throw ProcessingError("the simulated model overflowed at sample " +
                                      std::to_string(first + i) +
                                      " (an unstable AR part or a huge variance?)");
        ctx.produce(0, n);
        if (first + n == length_) ctx.finish_stream();
    }

    std::vector<std::string> summary() const override {
        return {std::to_string(states_) + " states, " + std::to_string(length_) + " samples"};
    }

protected:
    /// The model table to simulate.
    virtual Value model_value(const Parameters& p) const = 0;

private:
    std::uint64_t length_ = 0;
    std::size_t states_ = 0;
    std::optional<estimation::Simulator> simulator_;
};

/// `model_source`: any model in docs/models.md syntax.
class ModelSource final : public ModelSimulatorBase {
public:
    static BlockSpec spec() {
        return simulator_spec(
                   "model_source",
                   "Simulates a state-space model written in the docs/models.md syntax (the one "
                   "the estimator blocks read), so that one model serves simulation and "
                   "filtering.\n\n"
                   "Each sample draws x_k = Phi x_{k-1} + w_k, z_k = H x_k + v_k with the "
                   "filter's exact discretization for dt = 1 / sample_rate_hz (estimation "
                   "library Simulator: std::mt19937_64, std::normal_distribution). Stationary "
                   "components start from their stationary distribution, random walks and "
                   "trends at their initial value (default 0). Bit-identical for any chunk "
                   "size.")
            .param(ParamSpec::table("model", "the model: { noise = [ ... ], signal = [ ... ] }, "
                                             "one channel")
                       .require());
    }

protected:
    Value model_value(const Parameters& p) const override { return p.value("model"); }
};

/// A one-component simulator: its own parameters become the component's.
class ComponentSimulator : public ModelSimulatorBase {
protected:
    ComponentSimulator(std::string type, std::vector<std::string> keys)
        : type_(std::move(type))
        , keys_(std::move(keys)) {}

    Value model_value(const Parameters& p) const override {
        Value::Table component{{"type", Value(type_, p.block_location())}};
        for (const std::string& key : keys_)
            if (p.has(key)) component.emplace_back(key, p.value(key));
        Value::Array noise{Value(std::move(component), p.block_location())};
        return Value(Value::Table{{"noise", Value(std::move(noise), p.block_location())}},
                     p.block_location());
    }

    static BlockSpec initial_params(BlockSpec&& s) {
        return std::move(s)
            .param(ParamSpec::reals("initial", "initial state (one value per state; default 0)"))
            .param(ParamSpec::real("initial_variance",
                                   "variance of the initial state draw (default: stationary "
                                   "covariance, or an exact start at `initial`)")
                       .at_least(0));
    }

private:
    std::string type_;
    std::vector<std::string> keys_;
};

class RandomWalkSource final : public ComponentSimulator {
public:
    RandomWalkSource()
        : ComponentSimulator("random_walk",
                             {"q", "variance_per_step", "initial", "initial_variance"}) {}
    static BlockSpec spec() {
        return initial_params(
            simulator_spec("random_walk",
                           "A random walk x_{k+1} = x_k + w_k (e.g. a gyro's rate random "
                           "walk).\n\nvar(w) = q dt (q: density, unit^2/s; rate random walk K = "
                           "sqrt(q)) or variance_per_step. Starts at `initial` (default 0).")
                .param(ParamSpec::real("q", "noise density (unit^2/s)")
                           .in_unit("unit^2/s")
                           .at_least(0))
                .param(ParamSpec::real("variance_per_step", "variance of each step (unit^2)")
                           .at_least(0)));
    }
};

class GaussMarkovSource final : public ComponentSimulator {
public:
    GaussMarkovSource()
        : ComponentSimulator("gauss_markov", {"tau_s", "sigma", "alpha", "w_variance", "initial",
                                              "initial_variance"}) {}
    static BlockSpec spec() {
        return initial_params(
            simulator_spec(
                "gauss_markov",
                "A first-order Gauss-Markov (exponentially correlated) process.\n\nPhysical form "
                "(tau_s, sigma): phi = exp(-dt/tau), var(w) = sigma^2 (1 - phi^2), stationary "
                "standard deviation sigma. Paper form (alpha [, w_variance], section 3.2.1): "
                "x_{k+1} = e^-alpha x_k + alpha sqrt(1 - e^-2alpha) w_k, var(w) = w_variance "
                "(default 1). Starts from the stationary distribution.")
                .param(ParamSpec::real("tau_s", "correlation time").in_unit("s").above(0))
                .param(ParamSpec::real("sigma", "stationary standard deviation (unit)").at_least(0))
                .param(ParamSpec::real("alpha", "the paper's alpha (per sample)").above(0))
                .param(ParamSpec::real("w_variance", "paper form: variance of w (default 1)")
                           .at_least(0)));
    }
};

class IntegratedRandomWalkSource final : public ComponentSimulator {
public:
    IntegratedRandomWalkSource()
        : ComponentSimulator("integrated_random_walk",
                             {"sigma", "q", "initial", "initial_variance"}) {}
    static BlockSpec spec() {
        return initial_params(
            simulator_spec(
                "integrated_random_walk",
                "An integrated random walk (white noise integrated twice: the paper's model of "
                "the gyro's unbounded drift, section 5); the output is the value state.\n\n"
                "Paper form (sigma): [[1,1],[0,1]], G = [0, sigma]' per sample. Continuous form "
                "(q, density of the rate's driving noise, unit^2/s^3): [[1,dt],[0,1]], Q = q "
                "[[dt^3/3, dt^2/2],[dt^2/2, dt]]. Starts at `initial` = [value, rate] (default 0).")
                .param(ParamSpec::real("sigma", "paper form: standard deviation of the rate's "
                                                "step per sample")
                           .at_least(0))
                .param(ParamSpec::real("q", "continuous form: density (unit^2/s^3)").at_least(0)));
    }
};

class ArmaSource final : public ComponentSimulator {
public:
    ArmaSource()
        : ComponentSimulator("arma", {"ar", "ma", "poles", "zeros", "phi", "g", "variance", "sigma",
                                      "initial", "initial_variance"}) {}
    static BlockSpec spec() {
        return initial_params(
            simulator_spec(
                "arma",
                "An ARMA(p,q) process in state-space form (e.g. the paper's offset model of "
                "section 4.2: phi = [[1,1],[-0.5,0]], g = [1.1,-0.5], variance = 0.01).\n\n"
                "From coefficients: y_k = sum ar_i y_{k-i} + e_k + sum ma_j e_{k-j}; or from "
                "poles/zeros ([re, im] for one root of a complex pair); or the explicit matrices "
                "phi and g (x_{k+1} = phi x_k + g e_k, output x_1). var(e) = variance (or "
                "sigma^2). A stationary ARMA starts from its stationary covariance.")
                .param(ParamSpec::reals("ar", "AR coefficients a_1..a_p"))
                .param(ParamSpec::reals("ma", "MA coefficients b_1..b_q"))
                .param(ParamSpec::any("poles", "poles (numbers, or [re, im] pairs)"))
                .param(ParamSpec::any("zeros", "zeros (numbers, or [re, im] pairs)"))
                .param(ParamSpec::matrix("phi", "explicit state matrix (paper form)"))
                .param(ParamSpec::reals("g", "explicit noise input vector (paper form)"))
                .param(ParamSpec::real("variance", "innovation variance (unit^2)").at_least(0))
                .param(
                    ParamSpec::real("sigma", "innovation standard deviation (unit)").at_least(0)));
    }
};

} // namespace sensorflow::simulators
