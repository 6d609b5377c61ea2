// `rate_of_change`: the rate of change of a signal per second, from the difference of two samples
// `lag_s` apart. An example of an out-of-tree block: its spec, its start() that reads the
// parameters and the input stream's sample rate and unit, a process() loop that keeps its history
// across chunks, and a finish() that reports a figure. See README.md for a walk-through.
#include <sensorflow/sdk.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace example {

using namespace sensorflow;

class RateOfChange final : public Block {
public:
    // 1. The declaration: everything `sensorflow describe rate_of_change` shows and everything the
    //    graph file is checked against (type, range) before the block ever runs.
    static BlockSpec spec() {
        return BlockSpec("rate_of_change",
                         "Rate of change per second: out[n] = (in[n] - in[n-k]) / lag_s.\n\n"
                         "k = lag_s x sample rate, a whole number of samples. The first k outputs "
                         "are NaN (no earlier sample yet). A longer lag amplifies noise less, but "
                         "smooths and delays the rate by lag_s / 2.")
            .input("in", "the signal")
            .output("out", "its rate of change, in the signal's unit per second")
            // What the block does with missing (NaN) samples: shown by `describe`, reported by
            // every run that meets one. The difference is missing while either sample is.
            .on_missing(MissingPolicy::propagate,
                        "an output is missing when either sample it differences is, so for "
                        "lag_s after each missing sample")
            .param(ParamSpec::real("lag_s", "time between the two samples differenced (default: "
                                            "one sample period, the first difference)")
                       .in_unit("s")
                       .above(0)
                       .at_most(60))
            .uniform_rate_only();
    }

    // 2. start(): parameters are already checked against the spec (type, limits); what depends on
    //    the stream (here, its sample rate) is checked here, and reported at the parameter's place
    //    in the graph file with Parameters::fail (a ConfigError).
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        const StreamInfo& in = ctx.input(0);
        const double rate = in.sample_rate_hz;
        lag_ = 1;
        if (p.has("lag_s")) {
            const double samples = p.real("lag_s") * rate;
            const double whole = std::round(samples);
            if (whole < 1)
                p.fail("lag_s",
                       "shorter than one sample period (" + detail::format_real(1.0 / rate) +
                           " s at " + detail::format_real(rate) + " Hz)",
                       "use lag_s >= " + detail::format_real(1.0 / rate) + " or leave it out");
            if (std::abs(samples - whole) > 1e-6 * whole)
                p.fail("lag_s",
                       "not a whole number of sample periods (" + detail::format_real(samples) +
                           " samples at " + detail::format_real(rate) + " Hz)",
                       "use a multiple of " + detail::format_real(1.0 / rate) + " s");
            lag_ = static_cast<std::size_t>(whole);
        }
        scale_ = rate / static_cast<double>(lag_);
        // The output stream starts as a copy of the input's: only its unit changes.
        unit_ = per_second(in.unit);
        ctx.output(0).unit = unit_;
        // History of the last lag_ samples, NaN until filled: the first outputs are NaN by itself.
        history_.assign(lag_, std::numeric_limits<double>::quiet_NaN());
        next_ = 0;
        max_abs_ = 0.0;
    }

    // 3. process(): one call per chunk. The state is copied to locals for the loop and back after
    //    it (the compiler cannot keep members in registers across the stores to `out`).
    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        const auto out = ctx.out(0);
        double* const history = history_.data();
        const std::size_t lag = lag_;
        const double scale = scale_;
        std::size_t next = next_;
        double max_abs = max_abs_;
        for (std::size_t i = 0; i < in.size(); ++i) {
            const double rate = (in[i] - history[next]) * scale;
            history[next] = in[i];
            if (++next == lag) next = 0;
            out[i] = rate;
            if (std::abs(rate) > max_abs) max_abs = std::abs(rate); // false for NaN: skipped
        }
        next_ = next;
        max_abs_ = max_abs;
    }

    // 4. finish(): figures for the run's summary (printed by `sensorflow run`, collected by batch).
    void finish(FinishContext& ctx) override {
        ctx.report("max_abs_rate", max_abs_, unit_);
        ctx.report("lag_samples", static_cast<double>(lag_));
    }

private:
    // "deg/s" -> "deg/s^2", "m" -> "m/s"; an unknown unit stays unknown.
    static std::string per_second(const std::string& unit) {
        if (unit.empty()) return {};
        if (unit.ends_with("/s")) return unit + "^2";
        return unit + "/s";
    }

    std::vector<double> history_;
    std::size_t lag_ = 1, next_ = 0;
    double scale_ = 0.0, max_abs_ = 0.0;
    std::string unit_;
};

} // namespace example

// 5. Registration: the plugin's name and its blocks. This is the only symbol the runtime looks up.
SENSORFLOW_PLUGIN("rate_example", sensorflow::block<example::RateOfChange>())
