// FIR prefilter blocks (windowed-sinc low-pass, moving average) and `decimate`.
#pragma once

#include "sos_blocks.hpp"

#include <sensorflow/dsp/decimator.hpp>
#include <sensorflow/dsp/fir_design.hpp>
#include <sensorflow/dsp/fir_filter.hpp>

namespace sensorflow::prefilters {

/// Streaming FIR (scipy lfilter(taps, 1, x)), optionally starting from the steady state of the
/// first sample (lfilter_zi(taps, 1) * x[0]: as if the first value had been there forever).
class FirBlock : public Block {
public:
    static BlockSpec common(BlockSpec spec) {
        return std::move(spec)
            .input("in", "signal, uniformly sampled")
            .output("out", "filtered signal (same rate and unit; delayed (taps - 1) / 2 samples)")
            .param(ParamSpec::boolean("steady_state_start",
                                      "start as if the first sample had been there forever: no "
                                      "start-up transient")
                       .default_to(false))
            .uniform_rate_only()
            .on_missing(MissingPolicy::restart,
                        "output missing while the input is; at the next valid sample the "
                        "history is filled with that value (the steady state), so no missing "
                        "sample stays in the window");
    }
    void start(StartContext& ctx) final {
        fs_ = ctx.input(0).sample_rate_hz;
        filter_.emplace(design(ctx.params(), fs_));
        steady_ = ctx.params().boolean("steady_state_start");
    }
    void process(ProcessContext& ctx) final {
        const auto in = ctx.in(0);
        if (in.empty()) return;
        if (first_) {
            if (steady_) filter_->fill(in[0]);
            first_ = false;
        }
        const auto out = ctx.out(0);
        split_at_restarts(
            in, after_missing_, [&](std::size_t begin, std::size_t end, bool restart) {
                if (restart) filter_->fill(in[begin]);
                filter_->process(in.subspan(begin, end - begin), out.subspan(begin, end - begin));
            });
    }
    std::vector<std::string> summary() const override {
        const auto& taps = filter_->taps();
        std::vector<std::string> lines{what() + " at fs = " + hz_text(fs_) + ": " +
                                       std::to_string(taps.size()) + " taps" +
                                       (steady_ ? ", steady-state start" : "")};
        std::string line = "  taps:";
        for (std::size_t i = 0; i < taps.size(); ++i) {
            {
                line += ' ';
                line += number_text(taps[i]);
            }
            if (line.size() > 90 || i + 1 == taps.size()) {
                lines.push_back(line);
                line = "       ";
            }
        }
        return lines;
    }
    bool has_frequency_response() const override { return true; }
    std::complex<double> frequency_response(double frequency_hz) const override {
        const double f[1] = {frequency_hz};
        return dsp::fir_frequency_response(filter_->taps(), f, fs_)[0];
    }

protected:
    virtual std::vector<double> design(const Parameters& p, double fs_hz) = 0;
    virtual std::string what() const = 0;

private:
    double fs_ = 0.0;
    std::optional<dsp::FirFilter> filter_;
    bool steady_ = false, first_ = true, after_missing_ = false;
};

class FirLowpass final : public FirBlock {
public:
    static BlockSpec spec() {
        return common(BlockSpec("fir_lowpass",
                                "Linear-phase FIR low-pass by windowed sinc, unit DC gain: "
                                "scipy.signal.firwin(taps, cutoff_hz, window=..., fs=).")
                          .param(ParamSpec::integer("taps", "number of taps (filter length)")
                                     .default_to(31)
                                     .at_least(1)
                                     .at_most(1 << 16))
                          .param(ParamSpec::real("cutoff_hz", "-6 dB cutoff (below fs/2)")
                                     .in_unit("Hz")
                                     .require()
                                     .above(0))
                          .param(ParamSpec::string("window", "hamming, blackman or kaiser")
                                     .default_to("hamming")
                                     .one_of({"hamming", "blackman", "kaiser"}))
                          .param(ParamSpec::real("kaiser_beta",
                                                 "shape of the Kaiser window (window = kaiser)")
                                     .at_least(0)));
    }

protected:
    std::vector<double> design(const Parameters& p, double fs) override {
        window_.kind = *dsp::parse_window_kind(p.string("window"));
        if (window_.kind == dsp::WindowKind::kaiser) {
            if (!p.has("kaiser_beta"))
                p.fail("window", "a Kaiser window needs kaiser_beta",
                       "add kaiser_beta = 6.0 (larger: lower side lobes, wider transition)");
            window_.kaiser_beta = p.real("kaiser_beta");
        } else if (p.has("kaiser_beta")) {
            p.fail("kaiser_beta", "applies only with window = \"kaiser\"");
        }
        cutoff_ = p.real("cutoff_hz");
        const auto taps = static_cast<std::size_t>(p.integer("taps"));
        window_name_ = p.string("window");
        return designed(p, {{"numtaps", "taps"}},
                        [&] { return dsp::design_fir_lowpass(taps, cutoff_, fs, window_); });
    }
    std::string what() const override {
        std::string w = window_name_;
        if (window_.kind == dsp::WindowKind::kaiser)
            w += " (beta " + number_text(window_.kaiser_beta) + ")";
        return "FIR low-pass, cutoff " + hz_text(cutoff_) + ", " + w + " window";
    }

private:
    dsp::Window window_;
    std::string window_name_;
    double cutoff_ = 0.0;
};

class MovingAverage final : public FirBlock {
public:
    static BlockSpec spec() {
        return common(
            BlockSpec("moving_average", "Mean of the last `taps` samples (an FIR of equal taps).")
                .param(ParamSpec::integer("taps", "number of samples averaged")
                           .require()
                           .at_least(1)
                           .at_most(1 << 20)));
    }

protected:
    std::vector<double> design(const Parameters& p, double) override {
        const auto taps = static_cast<std::size_t>(p.integer("taps"));
        return designed(p, {{"length", "taps"}}, [&] { return dsp::design_moving_average(taps); });
    }
    std::string what() const override { return "moving average"; }
};

/// Anti-alias filter and integer downsampling: keeps samples 0, q, 2q, ... of the filtered
/// stream (scipy.signal.decimate(x, q, n, ftype, zero_phase=False)).
class Decimate final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("decimate",
                         "Anti-alias low-pass, then keeps every factor-th sample: the output rate "
                         "is the input's divided by factor (scipy.signal.decimate, "
                         "zero_phase=False).")
            .input("in", "signal, uniformly sampled")
            .output("out", "decimated signal (rate / factor)")
            .param(ParamSpec::integer("factor", "downsampling factor").require().at_least(2))
            .param(ParamSpec::string("filter",
                                     "anti-alias filter: chebyshev (Chebyshev I, 0.05 dB ripple, "
                                     "cutoff 0.8 fs / (2 factor)) or fir (Hamming windowed sinc, "
                                     "cutoff fs / (2 factor))")
                       .default_to("chebyshev")
                       .one_of({"chebyshev", "fir"}))
            .param(ParamSpec::integer("order", "anti-alias filter order (default: 8 for chebyshev, "
                                               "20 factor for fir)")
                       .at_least(1))
            .rate_changing()
            .uniform_rate_only()
            .on_missing(MissingPolicy::restart,
                        "an output is missing when its input sample is; at the next valid "
                        "sample the anti-alias filter restarts from its steady state for that "
                        "value, keeping the decimation phase");
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        fs_ = ctx.input(0).sample_rate_hz;
        factor_ = static_cast<int>(p.integer("factor"));
        chebyshev_ = p.string("filter") == "chebyshev";
        if (chebyshev_ && p.has("order") && p.integer("order") > dsp::max_iir_order)
            p.fail("order",
                   "a Chebyshev anti-alias filter has order 1 to " +
                       std::to_string(dsp::max_iir_order) + ", got " +
                       std::to_string(p.integer("order")),
                   "lower the order, or use filter = \"fir\"");
        const std::optional<int> order =
            p.has("order") ? std::optional<int>(static_cast<int>(p.integer("order")))
                           : std::nullopt;
        designed(p, {}, [&] {
            if (chebyshev_) {
                order_ = order.value_or(8);
                decimator_.emplace(dsp::Decimator::chebyshev(factor_, order_));
                // The same design as the decimator's, at the real rate, for describe/response.
                sos_ = dsp::design_chebyshev1(dsp::Band::lowpass, order_, 0.05,
                                              0.8 / factor_ * fs_ / 2.0, 0.0, fs_);
            } else {
                order_ = order.value_or(20 * factor_);
                decimator_.emplace(dsp::Decimator::fir(factor_, order));
                taps_ = dsp::design_fir_lowpass(static_cast<std::size_t>(order_) + 1,
                                                fs_ / (2.0 * factor_), fs_);
            }
            return 0;
        });
        ctx.set_rate_change({1, static_cast<std::uint32_t>(factor_)});
    }
    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        const auto out = ctx.out(0);
        std::size_t written = 0;
        split_at_restarts(
            in, after_missing_, [&](std::size_t begin, std::size_t end, bool restart) {
                if (restart) decimator_->restart_steady_state(in[begin]);
                written +=
                    decimator_->process(in.subspan(begin, end - begin), out.subspan(written));
            });
    }

    std::vector<std::string> summary() const override {
        std::vector<std::string> lines{
            "decimate by " + std::to_string(factor_) + ": " + hz_text(fs_) + " -> " +
            hz_text(fs_ / factor_) + ", anti-alias " +
            (chebyshev_ ? "Chebyshev I order " + std::to_string(order_) +
                              ", 0.05 dB ripple, cutoff " + hz_text(0.8 * fs_ / (2.0 * factor_)) +
                              ", " + std::to_string(sos_.size()) + " sections"
                        : "FIR Hamming, " + std::to_string(taps_.size()) + " taps, cutoff " +
                              hz_text(fs_ / (2.0 * factor_)))};
        append_section_lines(lines, sos_);
        return lines;
    }
    /// Response of the anti-alias filter, at the input rate, before downsampling.
    bool has_frequency_response() const override { return true; }
    std::complex<double> frequency_response(double frequency_hz) const override {
        const double f[1] = {frequency_hz};
        return chebyshev_ ? dsp::sos_frequency_response(sos_, f, fs_)[0]
                          : dsp::fir_frequency_response(taps_, f, fs_)[0];
    }

private:
    double fs_ = 0.0;
    int factor_ = 2, order_ = 8;
    bool chebyshev_ = true, after_missing_ = false;
    std::optional<dsp::Decimator> decimator_;
    dsp::Sos sos_;
    std::vector<double> taps_;
};

} // namespace sensorflow::prefilters
