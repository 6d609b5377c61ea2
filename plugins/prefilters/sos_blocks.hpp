// IIR prefilter blocks: a cascade of second-order sections designed in start() from physical
// parameters and the input's sample rate, run streaming (scipy's sosfilt, optionally from the
// steady state of the first sample like sosfilt_zi * x[0]) or zero-phase over the whole
// recording (scipy's sosfiltfilt, same default padding) in bounded memory.
//
// Why independent_inputs() for one-input filters: a block's production mode is fixed by its
// spec, and zero-phase filtering must emit its output after the end of its input (variable
// production). With independent inputs the streaming case still moves exactly
// min(input, room) samples per call, so one block type serves both modes without an internal
// FIFO.
#pragma once

#include "design_errors.hpp"

#include <sensorflow/dsp/exponential_smoother.hpp>
#include <sensorflow/dsp/frequency_response.hpp>
#include <sensorflow/dsp/iir_design.hpp>
#include <sensorflow/dsp/sos_filter.hpp>
#include <sensorflow/dsp/zero_phase_filter.hpp>

#include <charconv>
#include <memory>
#include <optional>

namespace sensorflow::prefilters {

/// Shortest text that reads back to the same double.
inline std::string number_text(double v) {
    char buf[32];
    auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, res.ptr);
}

inline std::string hz_text(double v) {
    return number_text(v) + " Hz";
}

/// One "section i: b0 b1 b2 a0 a1 a2" line per second-order section, for summary().
inline void append_section_lines(std::vector<std::string>& lines, const dsp::Sos& sos) {
    for (std::size_t i = 0; i < sos.size(); ++i) {
        std::string line = "  section " + std::to_string(i + 1) + ":";
        for (double c : sos[i]) {
            line += ' ';
            line += number_text(c);
        }
        lines.push_back(line);
    }
}

/// The options every SOS block shares, added to its own parameters.
inline BlockSpec sos_block_spec(BlockSpec spec) {
    return std::move(spec)
        .vector_input("in", "signal, uniformly sampled (each channel filtered alike)", any_channels)
        .vector_output("out", "filtered signal (same rate, unit and channels)", any_channels)
        .param(ParamSpec::boolean("steady_state_start",
                                  "start as if the first sample had been there forever "
                                  "(scipy sosfilt_zi scaled by the first value): no start-up "
                                  "transient")
                   .default_to(false))
        .param(ParamSpec::boolean("zero_phase",
                                  "forward-backward filtering over the whole recording (scipy "
                                  "sosfiltfilt): no delay, squared magnitude; output comes after "
                                  "the end of the input, memory bounded by spilling to disk")
                   .default_to(false))
        .param(ParamSpec::integer("padlen",
                                  "zero_phase: samples of odd extension at each end (default as "
                                  "scipy: 3 (2 sections + 1 - zeros at z = 0 ...))")
                   .at_least(0))
        .independent_inputs()
        .uniform_rate_only()
        .on_missing(MissingPolicy::restart,
                    "output missing while the input is; at the next valid sample the filter "
                    "restarts from its steady state for that value (no start-up transient, no "
                    "poisoned state); with zero_phase both passes restart the same way, so each "
                    "stretch between gaps is filtered on its own");
}

class SosBlock : public Block {
public:
    void start(StartContext& ctx) final {
        const Parameters& p = ctx.params();
        fs_ = ctx.input(0).sample_rate_hz;
        sos_ = design(p, fs_);
        const std::size_t channels = std::max<std::size_t>(1, ctx.input_channels(0));
        filters_.assign(channels, dsp::SosFilter(sos_));
        saved_ = filters_;
        after_missing_.assign(channels, false);
        steady_ = p.boolean("steady_state_start");
        zero_phase_ = p.boolean("zero_phase");
        if (p.has("padlen") && !zero_phase_)
            p.fail("padlen", "applies only with zero_phase = true");
        if (zero_phase_ && steady_)
            p.fail(
                "steady_state_start",
                "zero_phase chooses its own initial states (as sosfiltfilt); drop one of the two");
        if (zero_phase_) {
            padlen_ = p.has("padlen") ? static_cast<std::size_t>(p.integer("padlen"))
                                      : dsp::default_filtfilt_padlen(sos_);
            const auto& len = ctx.input(0).length;
            if (len && *len <= padlen_)
                p.fail(p.has("padlen") ? "padlen" : "zero_phase",
                       "the recording has " + std::to_string(*len) +
                           " samples; zero-phase filtering with padlen = " +
                           std::to_string(padlen_) + " needs more than that",
                       "use a longer recording, a smaller padlen, or zero_phase = false");
            scratch_ = ctx.scratch_dir();
            block_samples_ = std::max<std::size_t>(ctx.chunk_size(), 4096);
        }
    }

    void process(ProcessContext& ctx) final {
        if (zero_phase_) return process_zero_phase(ctx);
        const std::size_t n = std::min(ctx.in(0).size(), ctx.out(0).size());
        if (n > 0 && first_) {
            if (steady_)
                for (std::size_t c = 0; c < filters_.size(); ++c)
                    filters_[c].reset_steady_state(ctx.in(0, c)[0]);
            first_ = false;
        }
        // Optimistically, every channel not in a gap runs through the filter at once, in one
        // pass with the others. A missing sample poisons the recursion (y1 enters every output
        // through a1 y1, and 0 x NaN is NaN), so a valid last output proves there was none; a
        // missing one sends the channel back to its saved state and through the pieces of
        // split_at_restarts.
        together_.clear();
        together_in_.clear();
        together_out_.clear();
        auto in_pieces = [&](std::size_t c) {
            const auto in = ctx.in(0, c).first(n);
            const auto out = ctx.out(0, c).first(n);
            bool after_missing = after_missing_[c];
            split_at_restarts(in, after_missing,
                              [&](std::size_t begin, std::size_t end, bool restart) {
                                  if (restart) filters_[c].reset_steady_state(in[begin]);
                                  filters_[c].process(in.subspan(begin, end - begin),
                                                      out.subspan(begin, end - begin));
                              });
            after_missing_[c] = after_missing;
        };
        for (std::size_t c = 0; c < filters_.size(); ++c) {
            if (after_missing_[c] || n == 0) {
                in_pieces(c);
                continue;
            }
            saved_[c] = filters_[c];
            together_.push_back(&filters_[c]);
            together_in_.push_back(ctx.in(0, c).first(n));
            together_out_.push_back(ctx.out(0, c).first(n));
        }
        dsp::SosFilter::process_together(together_, together_in_, together_out_);
        for (std::size_t i = 0; i < together_.size(); ++i) {
            const auto c = static_cast<std::size_t>(together_[i] - filters_.data());
            if (!is_missing(together_out_[i].back())) {
                ctx.output_has_no_missing(0, c); // the recursion would have kept a NaN
                continue;
            }
            filters_[c] = saved_[c];
            in_pieces(c);
        }
        ctx.consume(0, n);
        ctx.produce(0, n);
        if (ctx.end_of_input() && n == ctx.in(0).size()) ctx.finish_stream();
    }

    std::vector<std::string> summary() const override {
        std::vector<std::string> lines;
        lines.push_back(
            what() + " at fs = " + hz_text(fs_) + ": " + std::to_string(sos_.size()) +
            " second-order section(s) [b0 b1 b2 a0 a1 a2]" +
            (zero_phase_ ? ", zero-phase (forward-backward, padlen " + std::to_string(padlen_) + ")"
                         : "") +
            (steady_ ? ", steady-state start" : ""));
        append_section_lines(lines, sos_);
        return lines;
    }
    bool has_frequency_response() const override { return true; }
    std::complex<double> frequency_response(double frequency_hz) const override {
        const double f[1] = {frequency_hz};
        const std::complex<double> h = dsp::sos_frequency_response(sos_, f, fs_)[0];
        return zero_phase_ ? std::complex<double>(std::norm(h), 0.0) : h;
    }

    const dsp::Sos& sos() const { return sos_; }

protected:
    void process_zero_phase(ProcessContext& ctx) {
        const std::size_t channels = filters_.size();
        if (zero_phase_filters_.empty()) {
            dsp::ZeroPhaseOptions options;
            options.padlen = padlen_;
            options.block_samples = block_samples_;
            for (std::size_t c = 0; c < channels; ++c)
                zero_phase_filters_.push_back(
                    std::make_unique<dsp::ZeroPhaseFilter>(sos_, scratch_, options));
        }
        const std::size_t n = ctx.in(0).size();
        for (std::size_t c = 0; c < channels && n > 0; ++c)
            zero_phase_filters_[c]->push(ctx.in(0, c));
        ctx.consume(0, n);
        if (!ctx.end_of_input()) return;
        if (!backward_done_) {
            try {
                for (auto& f : zero_phase_filters_) f->finish();
            } catch (const dsp::FilterDesignError&) {
                throw DataError("the recording has " +
                                std::to_string(zero_phase_filters_[0]->samples_pushed()) +
                                " samples; zero-phase filtering with padlen = " +
                                std::to_string(padlen_) + " needs more than that");
            }
            backward_done_ = true;
        }
        std::size_t drained = 0;
        for (std::size_t c = 0; c < channels; ++c)
            drained = zero_phase_filters_[c]->drain(ctx.out(0, c));
        ctx.produce(0, drained);
        if (zero_phase_filters_[0]->samples_remaining() == 0) ctx.finish_stream();
    }

    /// The sections for sample rate `fs_hz`; throws ConfigError at the offending parameter.
    virtual dsp::Sos design(const Parameters& params, double fs_hz) = 0;
    /// One line saying what was designed ("Butterworth low-pass, order 4, cutoff 5 Hz").
    virtual std::string what() const = 0;

private:
    double fs_ = 0.0;
    dsp::Sos sos_;
    std::vector<dsp::SosFilter> filters_; // one per channel
    std::vector<dsp::SosFilter> saved_;   // their states before the current span
    std::vector<dsp::SosFilter*> together_;
    std::vector<std::span<const double>> together_in_;
    std::vector<std::span<double>> together_out_;
    bool steady_ = false, zero_phase_ = false, first_ = true, backward_done_ = false;
    std::vector<bool> after_missing_;
    std::size_t padlen_ = 0, block_samples_ = 65536;
    std::filesystem::path scratch_;
    std::vector<std::unique_ptr<dsp::ZeroPhaseFilter>> zero_phase_filters_;
};

/// Reads `band` and its edges: cutoff_hz for low/high-pass, low_hz and high_hz for band filters.
struct BandEdges {
    dsp::Band band = dsp::Band::lowpass;
    double f1 = 0.0, f2 = 0.0;

    static BandEdges read(const Parameters& p) {
        BandEdges e;
        e.band = *dsp::parse_band(p.string("band"));
        const bool two = e.band == dsp::Band::bandpass || e.band == dsp::Band::bandstop;
        const std::string band(dsp::band_name(e.band));
        if (two) {
            if (p.has("cutoff_hz"))
                p.fail("cutoff_hz", "a " + band + " filter has two edges, not one cutoff",
                       "give low_hz and high_hz instead");
            for (const char* edge : {"low_hz", "high_hz"})
                if (!p.has(edge))
                    throw ConfigError(std::string("a ") + band + " filter needs " + edge,
                                      p.block_location(),
                                      std::string("add ") + edge + " = ... (Hz)");
            e.f1 = p.real("low_hz");
            e.f2 = p.real("high_hz");
        } else {
            for (const char* edge : {"low_hz", "high_hz"})
                if (p.has(edge))
                    p.fail(edge, "a " + band + " filter has one cutoff, not band edges",
                           "give cutoff_hz instead (or band = \"bandpass\" / \"bandstop\")");
            if (!p.has("cutoff_hz"))
                throw ConfigError("a " + band + " filter needs cutoff_hz", p.block_location(),
                                  "add cutoff_hz = ... (Hz)");
            e.f1 = p.real("cutoff_hz");
        }
        return e;
    }
    bool two_edges() const { return band == dsp::Band::bandpass || band == dsp::Band::bandstop; }
    std::string text() const {
        std::string s(dsp::band_name(band));
        if (two_edges()) return s + " " + hz_text(f1) + " to " + hz_text(f2);
        return s + ", cutoff " + hz_text(f1);
    }
};

inline BlockSpec band_params(BlockSpec spec) {
    return std::move(spec)
        .param(ParamSpec::string("band", "lowpass, highpass, bandpass or bandstop")
                   .default_to("lowpass")
                   .one_of({"lowpass", "highpass", "bandpass", "bandstop"}))
        .param(ParamSpec::integer("order",
                                  "filter order (band-pass and band-stop filters have twice as "
                                  "many poles)")
                   .default_to(4)
                   .at_least(dsp::min_iir_order)
                   .at_most(dsp::max_iir_order))
        .param(ParamSpec::real("cutoff_hz", "cutoff of a lowpass or highpass (below fs/2)")
                   .in_unit("Hz")
                   .above(0))
        .param(ParamSpec::real("low_hz", "lower band edge of a bandpass or bandstop")
                   .in_unit("Hz")
                   .above(0))
        .param(ParamSpec::real("high_hz", "upper band edge of a bandpass or bandstop")
                   .in_unit("Hz")
                   .above(0));
}

template <class Design>
dsp::Sos design_band(const Parameters& p, const BandEdges& e, Design&& design) {
    if (e.two_edges())
        return designed(p, {{"f1_hz", "low_hz"}, {"f2_hz", "high_hz"}},
                        std::forward<Design>(design));
    return designed(p, {{"f1_hz", "cutoff_hz"}}, std::forward<Design>(design));
}

class Butterworth final : public SosBlock {
public:
    static BlockSpec spec() {
        return sos_block_spec(band_params(BlockSpec(
            "butterworth",
            "Butterworth IIR filter (maximally flat pass band) as second-order sections, designed "
            "for the input's sample rate: scipy.signal.butter(order, ..., fs=, output='sos').")));
    }

protected:
    dsp::Sos design(const Parameters& p, double fs) override {
        edges_ = BandEdges::read(p);
        order_ = static_cast<int>(p.integer("order"));
        return design_band(p, edges_, [&] {
            return dsp::design_butterworth(edges_.band, order_, edges_.f1, edges_.f2, fs);
        });
    }
    std::string what() const override {
        return "Butterworth " + edges_.text() + ", order " + std::to_string(order_);
    }

private:
    BandEdges edges_;
    int order_ = 0;
};

class Chebyshev1 final : public SosBlock {
public:
    static BlockSpec spec() {
        return sos_block_spec(
            band_params(BlockSpec("chebyshev1",
                                  "Chebyshev type I IIR filter (equiripple pass band, steeper "
                                  "roll-off) as second-order sections: "
                                  "scipy.signal.cheby1(order, ripple_db, ..., fs=, output='sos').")
                            .param(ParamSpec::real("ripple_db", "pass-band ripple, peak to peak")
                                       .in_unit("dB")
                                       .default_to(1.0)
                                       .above(0))));
    }

protected:
    dsp::Sos design(const Parameters& p, double fs) override {
        edges_ = BandEdges::read(p);
        order_ = static_cast<int>(p.integer("order"));
        ripple_ = p.real("ripple_db");
        return design_band(p, edges_, [&] {
            return dsp::design_chebyshev1(edges_.band, order_, ripple_, edges_.f1, edges_.f2, fs);
        });
    }
    std::string what() const override {
        return "Chebyshev I " + edges_.text() + ", order " + std::to_string(order_) + ", ripple " +
               number_text(ripple_) + " dB";
    }

private:
    BandEdges edges_;
    int order_ = 0;
    double ripple_ = 0.0;
};

class Notch final : public SosBlock {
public:
    static BlockSpec spec() {
        return sos_block_spec(
            BlockSpec("notch",
                      "Second-order notch removing one frequency (mains hum, a vibration mode): "
                      "scipy.signal.iirnotch(centre_hz, quality, fs=).")
                .param(ParamSpec::real("centre_hz", "frequency to remove (below fs/2)")
                           .in_unit("Hz")
                           .require()
                           .above(0))
                .param(ParamSpec::real("quality", "quality factor: centre_hz / -3 dB bandwidth")
                           .default_to(30.0)
                           .above(0)));
    }

protected:
    dsp::Sos design(const Parameters& p, double fs) override {
        centre_ = p.real("centre_hz");
        quality_ = p.real("quality");
        // iirnotch's bandwidth w0 / Q (w0 = 2 f0 / fs) must stay below Nyquist: at or above it
        // the design is degenerate or unstable.
        if (!(quality_ > 2.0 * centre_ / fs))
            p.fail("quality",
                   "must be above 2 centre_hz / fs = " + number_text(2.0 * centre_ / fs) +
                       " (the -3 dB bandwidth centre_hz / quality must stay below fs / 2)",
                   "a notch is narrow: quality = 30 is usual");
        return designed(p, {{"f0_hz", "centre_hz"}},
                        [&] { return dsp::Sos{dsp::design_notch(centre_, quality_, fs)}; });
    }
    std::string what() const override {
        return "notch at " + hz_text(centre_) + ", quality " + number_text(quality_);
    }

private:
    double centre_ = 0.0, quality_ = 0.0;
};

class ExponentialSmoothing final : public SosBlock {
public:
    static BlockSpec spec() {
        return sos_block_spec(
            BlockSpec("exponential_smoothing",
                      "First-order low-pass y += a (x - y), a = 1 - exp(-dt / tau_s): the exact "
                      "discretisation of tau dy/dt + y = x (unity DC gain).")
                .param(ParamSpec::real("tau_s", "time constant").in_unit("s").require().above(0)));
    }

protected:
    dsp::Sos design(const Parameters& p, double fs) override {
        tau_ = p.real("tau_s");
        return designed(p, {},
                        [&] { return dsp::Sos{dsp::exponential_smoothing_section(tau_, fs)}; });
    }
    std::string what() const override {
        return "exponential smoothing, tau " + number_text(tau_) + " s";
    }

private:
    double tau_ = 0.0;
};

} // namespace sensorflow::prefilters
