// `gyro`: a simulated single-axis silicon gyro after the paper's section 5 test (35 min at rest
// and then at 100 deg/s), with the truth next to the measurement so that a correction chain can be
// judged term by term:
//
//   rate = Q(S(k(T) true_rate + true_offset + n)),  n white, std N sqrt(fs) per sample
//   true_offset = bias_gm + rate_rw + drift_irw + thermal_bias
//   k(T) = (1 + scale_error) (1 + scale_tc_per_degc dT),  thermal_bias = sum_i c_i dT^i,
//   dT = T - thermal_ref_degc, T the noise-free temperature
//
// S saturates at +-full_scale_dps and Q rounds to the nearest of 2^adc_bits codes over that range.
// `true_offset` thus holds every additive error except the white noise: what an offset estimator
// should track, so that its error is (estimate - true_offset). The scale-factor error
// (k - 1) true_rate, the white noise, the quantization and the saturation are not in it.
//
// The default drift density: an integrated random walk x'' = w of density q has
// var x(T) = q T^3 / 3, so 1 sigma = 0.05 deg/s after T = 35 min = 2100 s gives
// q = 3 (0.05)^2 / 2100^3 = 8.0985e-13 (deg/s)^2/s^3.
//
// Samples are drawn one after another in a fixed order whatever the chunk size, and the state is
// a handful of numbers: any length runs in constant memory, bit-identical for any chunk size.
#pragma once

#include "gyro_noise.hpp"

#include <sensorflow/sdk.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace sensorflow::gyro {

inline constexpr double default_irw_q = 3.0 * 0.05 * 0.05 / (2100.0 * 2100.0 * 2100.0);

class GyroSource final : public Block {
public:
    enum Port : std::size_t {
        rate,
        temperature,
        true_rate,
        true_offset,
        bias_gm,
        rate_rw,
        drift_irw,
        thermal_bias,
        port_count
    };

    static BlockSpec spec() {
        return BlockSpec(
                   "gyro",
                   "Simulated MEMS gyro (paper section 5): measured rate, temperature, the true "
                   "rate and offset, and each offset component; seeded.\n\n"
                   "rate = Q(S(k(T) true_rate + true_offset + white noise)); true_offset = "
                   "bias_gm + rate_rw + drift_irw + thermal_bias (every additive error except the "
                   "white noise; not the scale-factor error, quantization or saturation). k(T) = "
                   "(1 + scale_error)(1 + scale_tc_per_degc dT), thermal_bias = sum c_i dT^i, dT = "
                   "T - thermal_ref_degc with T the noise-free temperature. White noise: "
                   "per-sample "
                   "std arw sqrt(fs). Gauss-Markov bias: phi = exp(-dt/tau), stationary start. "
                   "Rate "
                   "random walk: increments of variance rrw^2 dt from 0. Drift: x'' = w of density "
                   "irw_q, exact discretization, from rest at 0; var x(t) = irw_q t^3/3 (the "
                   "default gives 0.05 deg/s at 2100 s). Q: nearest of 2^adc_bits codes of "
                   "2 full_scale_dps / 2^adc_bits deg/s, saturating at the extreme codes.\n\n"
                   "Scenarios (defaults of the parameters marked 'scenario'): step = 35 min, "
                   "warm-up temperature 25 + 12 (1 - exp(-t/600 s)) degC, 0 -> 100 deg/s at "
                   "1050 s; static = 4 h at rest, same warm-up (for identification); "
                   "thermal_ramp = 1 h at rest, temperature 10 -> 50 -> 10 degC in two linear "
                   "ramps (for calibration). Each term is set by its own parameter; 0 disables "
                   "it. Constant memory, bit-identical for any chunk size.")
            .output("rate", "measured angular rate, deg/s")
            .output("temperature", "measured temperature (true plus white noise), degC")
            .output("true_rate", "true angular rate, deg/s")
            .output("true_offset",
                    "bias_gm + rate_rw + drift_irw + thermal_bias: the measurement minus "
                    "k(T) true_rate, white noise and quantization, deg/s")
            .output("bias_gm", "Gauss-Markov bias, deg/s")
            .output("rate_rw", "rate random walk, deg/s")
            .output("drift_irw", "integrated-random-walk drift, deg/s")
            .output("thermal_bias", "thermal bias sum c_i dT^i, deg/s")
            .param(ParamSpec::string("scenario", "preset of the scenario-dependent defaults")
                       .default_to("step")
                       .one_of({"step", "static", "thermal_ramp"}))
            .param(ParamSpec::real("sample_rate_hz", "sample rate")
                       .in_unit("Hz")
                       .default_to(100.0)
                       .above(0))
            .param(ParamSpec::real("duration_s",
                                   "length of the recording (or give samples); scenario: 2100 s, "
                                   "14400 s, 3600 s (2 ramp_s when ramp_s is given)")
                       .in_unit("s")
                       .above(0))
            .param(
                ParamSpec::integer("samples", "number of samples (or give duration_s)").at_least(1))
            .param(ParamSpec::integer("seed", "random seed (same seed, same samples)")
                       .default_to(1)
                       .at_least(0))
            .param(ParamSpec::real("initial_rate_dps", "true rate before the step")
                       .in_unit("deg/s")
                       .default_to(0.0))
            .param(ParamSpec::real("step_rate_dps",
                                   "true rate from step_time_s on; scenario: 100 for step, "
                                   "initial_rate_dps (no step) otherwise")
                       .in_unit("deg/s"))
            .param(ParamSpec::real("step_time_s",
                                   "time of the step (first sample at or after it takes "
                                   "step_rate_dps); default 1050 s")
                       .in_unit("s")
                       .at_least(0))
            .param(ParamSpec::string("temperature_profile",
                                     "warmup: ambient + rise (1 - exp(-t/tau)); ramp: low -> high "
                                     "-> low; scenario: ramp for thermal_ramp, warmup otherwise")
                       .one_of({"warmup", "ramp"}))
            .param(ParamSpec::real("ambient_degc", "warm-up: temperature at t = 0")
                       .in_unit("degC")
                       .default_to(25.0))
            .param(ParamSpec::real("warmup_rise_degc", "warm-up: final rise above ambient")
                       .in_unit("degC")
                       .default_to(12.0))
            .param(ParamSpec::real("warmup_tau_s", "warm-up: time constant")
                       .in_unit("s")
                       .default_to(600.0)
                       .above(0))
            .param(ParamSpec::real("ramp_low_degc", "ramp: start and end temperature")
                       .in_unit("degC")
                       .default_to(10.0))
            .param(ParamSpec::real("ramp_high_degc", "ramp: turning temperature")
                       .in_unit("degC")
                       .default_to(50.0))
            .param(ParamSpec::real("ramp_s",
                                   "ramp: duration of each of the two ramps (then holds at low); "
                                   "default half the recording")
                       .in_unit("s")
                       .above(0))
            .param(ParamSpec::real("temperature_noise_degc",
                                   "std of the white noise on the temperature output")
                       .in_unit("degC")
                       .default_to(0.05)
                       .at_least(0))
            .param(ParamSpec::real("thermal_ref_degc", "reference temperature of dT")
                       .in_unit("degC")
                       .default_to(25.0))
            .param(ParamSpec::reals("thermal_bias_dps",
                                    "thermal bias coefficients c_0, c_1, ... of dT^0, dT^1, ... "
                                    "(deg/s, deg/s/degC, deg/s/degC^2, ...)")
                       .in_unit("deg/s/degC^i")
                       .default_to(Value::Array{Value(0.5), Value(0.01), Value(5e-4)}))
            .param(ParamSpec::real("scale_error", "scale-factor error at the reference "
                                                  "temperature (k = 1 + scale_error)")
                       .default_to(0.005)
                       .above(-1))
            .param(ParamSpec::real("scale_tc_per_degc", "relative scale-factor change per degC")
                       .in_unit("1/degC")
                       .default_to(1e-4))
            .param(ParamSpec::real("arw_dps_per_sqrt_hz",
                                   "angle random walk: density N of the white rate noise")
                       .in_unit("deg/s/sqrt(Hz)")
                       .default_to(0.005)
                       .at_least(0))
            .param(ParamSpec::real("gm_sigma_dps", "Gauss-Markov bias: stationary std")
                       .in_unit("deg/s")
                       .default_to(0.002)
                       .at_least(0))
            .param(ParamSpec::real("gm_tau_s", "Gauss-Markov bias: correlation time")
                       .in_unit("s")
                       .default_to(100.0)
                       .above(0))
            .param(ParamSpec::real("rrw_dps_per_sqrt_s", "rate random walk K")
                       .in_unit("deg/s/sqrt(s)")
                       .default_to(1e-4)
                       .at_least(0))
            .param(ParamSpec::real("irw_q",
                                   "drift: density q of w in x'' = w; var x(t) = q t^3/3 (default "
                                   "3 (0.05)^2 / 2100^3: 0.05 deg/s at 35 min)")
                       .in_unit("(deg/s)^2/s^3")
                       .default_to(default_irw_q)
                       .at_least(0))
            .param(ParamSpec::real("full_scale_dps", "saturation at +-full_scale_dps (0: none)")
                       .in_unit("deg/s")
                       .default_to(250.0)
                       .at_least(0))
            .param(ParamSpec::integer("adc_bits", "quantization over +-full_scale_dps (0: none)")
                       .default_to(16)
                       .at_least(0)
                       .at_most(32));
    }

    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        const std::string scenario = p.string("scenario");
        fs_ = p.real("sample_rate_hz");
        const double dt = 1.0 / fs_;

        ramp_ = p.has("temperature_profile") ? p.string("temperature_profile") == "ramp"
                                             : scenario == "thermal_ramp";
        read_length(p, scenario);
        const double duration = static_cast<double>(length_) / fs_;

        initial_rate_ = p.real("initial_rate_dps");
        step_rate_ = p.has("step_rate_dps") ? p.real("step_rate_dps")
                     : scenario == "step"   ? 100.0
                                            : initial_rate_;
        const double step_time = p.has("step_time_s") ? p.real("step_time_s") : 1050.0;
        const bool has_step = step_rate_ != initial_rate_;
        if (!has_step && p.has("step_time_s"))
            p.fail("step_time_s", "is set, but step_rate_dps equals initial_rate_dps: no step",
                   "set step_rate_dps to the rate after the step");
        // The first sample at or after the step time takes the new rate.
        step_index_ =
            has_step ? static_cast<std::uint64_t>(std::ceil(step_time * fs_ - 1e-9)) : length_;
        if (has_step && (step_index_ == 0 || step_index_ >= length_))
            p.fail(p.has("step_time_s")     ? "step_time_s"
                   : p.has("step_rate_dps") ? "step_rate_dps"
                   : p.has("samples")       ? "samples"
                                            : "duration_s",
                   "the step at " + detail::format_real(step_time) +
                       " s is outside the recording (0 .. " + detail::format_real(duration) + " s)",
                   "give 0 < step_time_s < the duration, or a longer duration_s");

        ambient_ = p.real("ambient_degc");
        rise_ = p.real("warmup_rise_degc");
        warmup_tau_ = p.real("warmup_tau_s");
        low_ = p.real("ramp_low_degc");
        high_ = p.real("ramp_high_degc");
        ramp_s_ = p.has("ramp_s") ? p.real("ramp_s") : duration / 2;
        temperature_noise_ = p.real("temperature_noise_degc");
        t_ref_ = p.real("thermal_ref_degc");
        thermal_ = p.reals("thermal_bias_dps");
        scale0_ = 1.0 + p.real("scale_error");
        scale_tc_ = p.real("scale_tc_per_degc");

        white_sigma_ = p.real("arw_dps_per_sqrt_hz") * std::sqrt(fs_);
        full_scale_ = p.real("full_scale_dps");
        const auto bits = p.integer("adc_bits");
        if (bits > 0 && full_scale_ == 0)
            p.fail("full_scale_dps", "quantization needs a range, but full_scale_dps = 0",
                   "set full_scale_dps, or adc_bits = 0 for no quantization");
        lsb_ = bits > 0 ? 2 * full_scale_ / std::ldexp(1.0, static_cast<int>(bits)) : 0.0;
        max_code_ = bits > 0 ? std::ldexp(1.0, static_cast<int>(bits) - 1) - 1 : 0.0;

        const auto seed = static_cast<std::uint64_t>(p.integer("seed"));
        white_.seed(seed, Term::white_rate);
        temperature_draw_.seed(seed, Term::temperature);
        gm_.start(p.real("gm_sigma_dps"), p.real("gm_tau_s"), dt, seed);
        rrw_.start(p.real("rrw_dps_per_sqrt_s"), dt, seed);
        irw_.start(p.real("irw_q"), dt, seed);

        static const char* const names[port_count] = {"rate",        "temperature", "true_rate",
                                                      "true_offset", "bias_gm",     "rate_rw",
                                                      "drift_irw",   "thermal_bias"};
        for (std::size_t port = 0; port < port_count; ++port) {
            StreamInfo& out = ctx.output(port);
            out.sample_rate_hz = fs_;
            out.unit = port == temperature ? "degC" : "deg/s";
            out.name = ctx.instance_name() + "." + names[port];
            out.length = length_;
        }
        description_ =
            scenario + ", " + std::to_string(length_) + " samples at " + detail::format_real(fs_) +
            " Hz, step " + (has_step ? "at sample " + std::to_string(step_index_) : "none") +
            ", white noise " + detail::format_real(white_sigma_) + " deg/s per sample, LSB " +
            (lsb_ > 0 ? detail::format_real(lsb_) + " deg/s" : "none");
    }

    void process(ProcessContext& ctx) override {
        const std::uint64_t first = ctx.out_position(rate);
        const auto n = static_cast<std::size_t>(
            std::min<std::uint64_t>(ctx.out(rate).size(), length_ - first));
        double* out[port_count];
        for (std::size_t port = 0; port < port_count; ++port) out[port] = ctx.out(port).data();
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint64_t k = first + i;
            const double t = static_cast<double>(k) / fs_;
            const double temp = true_temperature(t);
            const double d = temp - t_ref_;
            double thermal = 0.0;
            for (std::size_t c = thermal_.size(); c-- > 0;) thermal = thermal * d + thermal_[c];
            const double scale = scale0_ * (1.0 + scale_tc_ * d);
            const double truth = k < step_index_ ? initial_rate_ : step_rate_;
            const double offset = gm_.value() + rrw_.value() + irw_.value() + thermal;
            const double sensed = scale * truth + offset + white_sigma_ * white_();

            out[rate][i] = digitize(sensed);
            out[temperature][i] = temp + temperature_noise_ * temperature_draw_();
            out[true_rate][i] = truth;
            out[true_offset][i] = offset;
            out[bias_gm][i] = gm_.value();
            out[rate_rw][i] = rrw_.value();
            out[drift_irw][i] = irw_.value();
            out[thermal_bias][i] = thermal;
            gm_.advance();
            rrw_.advance();
            irw_.advance();
        }
        ctx.produce_all(n);
        if (first + n == length_) ctx.finish_stream();
    }

    std::vector<std::string> summary() const override { return {description_}; }

private:
    void read_length(const Parameters& p, const std::string& scenario) {
        if (p.has("duration_s") && p.has("samples"))
            p.fail("samples", "give either duration_s or samples, not both");
        double duration = scenario == "static"         ? 14400.0
                          : scenario == "thermal_ramp" ? 3600.0
                                                       : 2100.0;
        if (scenario == "thermal_ramp" && p.has("ramp_s")) duration = 2 * p.real("ramp_s");
        if (p.has("samples"))
            length_ = static_cast<std::uint64_t>(p.integer("samples"));
        else
            length_ = static_cast<std::uint64_t>(
                std::llround((p.has("duration_s") ? p.real("duration_s") : duration) * fs_));
        if (length_ == 0) p.fail("duration_s", "the recording would have no sample");
    }

    double true_temperature(double t) const {
        if (!ramp_) return ambient_ + rise_ * (1.0 - std::exp(-t / warmup_tau_));
        if (t <= ramp_s_) return low_ + (high_ - low_) * t / ramp_s_;
        if (t <= 2 * ramp_s_) return high_ - (high_ - low_) * (t - ramp_s_) / ramp_s_;
        return low_;
    }

    double digitize(double x) const {
        if (lsb_ > 0)
            return lsb_ * std::clamp(std::floor(x / lsb_ + 0.5), -max_code_ - 1, max_code_);
        if (full_scale_ > 0) return std::clamp(x, -full_scale_, full_scale_);
        return x;
    }

    double fs_ = 100.0;
    std::uint64_t length_ = 0, step_index_ = 0;
    double initial_rate_ = 0.0, step_rate_ = 0.0;
    bool ramp_ = false;
    double ambient_ = 25.0, rise_ = 12.0, warmup_tau_ = 600.0;
    double low_ = 10.0, high_ = 50.0, ramp_s_ = 1800.0;
    double temperature_noise_ = 0.0, t_ref_ = 25.0;
    std::vector<double> thermal_;
    double scale0_ = 1.0, scale_tc_ = 0.0;
    double white_sigma_ = 0.0, full_scale_ = 0.0, lsb_ = 0.0, max_code_ = 0.0;
    NormalStream white_, temperature_draw_;
    GaussMarkov gm_;
    RandomWalk rrw_;
    IntegratedRandomWalk irw_;
    std::string description_;
};

} // namespace sensorflow::gyro
