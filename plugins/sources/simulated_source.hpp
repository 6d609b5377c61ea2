// What every simulator shares: sample rate, length (duration or sample count), unit, seed.
// A simulator only writes generate(): its samples for stream indices first .. first+n-1,
// called in order, so the output does not depend on the chunk size.
#pragma once

#include <sensorflow/sdk.hpp>

#include <cmath>
#include <cstdint>
#include <random>

namespace sensorflow::sources {

/// The parameters every simulator takes, added to its own.
inline BlockSpec simulator_spec(std::string type, std::string doc) {
    return BlockSpec(std::move(type), std::move(doc))
        .output("out", "simulated signal")
        .param(ParamSpec::real("sample_rate_hz", "sample rate")
                   .in_unit("Hz")
                   .default_to(100.0)
                   .above(0))
        .param(ParamSpec::real("duration_s", "length of the recording (or give samples)")
                   .in_unit("s")
                   .above(0))
        .param(ParamSpec::integer("samples", "number of samples (or give duration_s)").at_least(1))
        .param(ParamSpec::string("unit", "unit of the signal, e.g. \"deg/s\"").default_to(""))
        .param(ParamSpec::string("name", "name of the stream").default_to(""))
        .param(ParamSpec::integer("seed", "random seed (same seed, same samples)")
                   .default_to(1)
                   .at_least(0));
}

class SimulatedSource : public Block {
public:
    void start(StartContext& ctx) final {
        const Parameters& p = ctx.params();
        rate_ = p.real("sample_rate_hz");
        if (p.has("duration_s") && p.has("samples"))
            p.fail("samples", "give either duration_s or samples, not both");
        if (p.has("samples"))
            length_ = static_cast<std::uint64_t>(p.integer("samples"));
        else
            length_ = static_cast<std::uint64_t>(
                std::llround((p.has("duration_s") ? p.real("duration_s") : 10.0) * rate_));
        if (length_ == 0) p.fail("duration_s", "the recording would have no sample");
        StreamInfo& out = ctx.output(0);
        out.sample_rate_hz = rate_;
        out.unit = p.string("unit");
        out.name = p.string("name").empty() ? ctx.instance_name() : p.string("name");
        out.length = length_;
        rng_.seed(static_cast<std::uint64_t>(p.integer("seed")));
        configure(p);
    }

    void process(ProcessContext& ctx) final {
        const std::span<double> out = ctx.out(0);
        const std::uint64_t first = ctx.out_position(0);
        const std::size_t n =
            static_cast<std::size_t>(std::min<std::uint64_t>(out.size(), length_ - first));
        generate(out.first(n), first);
        ctx.produce(0, n);
        if (first + n == length_) ctx.finish_stream();
    }

protected:
    /// Reads the simulator's own parameters.
    virtual void configure(const Parameters& p) = 0;
    virtual void generate(std::span<double> out, std::uint64_t first) = 0;

    double time_of(std::uint64_t index) const { return static_cast<double>(index) / rate_; }
    double sample_rate() const { return rate_; }
    std::mt19937_64& rng() { return rng_; }

private:
    double rate_ = 0.0;
    std::uint64_t length_ = 0;
    std::mt19937_64 rng_;
};

} // namespace sensorflow::sources
