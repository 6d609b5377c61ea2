// What every simulator shares: sample rate, length (duration or sample count), unit, seed.
// A simulator only writes generate(): its samples for stream indices first .. first+n-1,
// called in order, so the output does not depend on the chunk size.
#pragma once

#include <sensorflow/sdk.hpp>
#include <sensorflow/simulated_recording.hpp>

#include <cmath>
#include <cstdint>
#include <random>

namespace sensorflow::sources {

class SimulatedSource : public Block {
public:
    void start(StartContext& ctx) final {
        const Parameters& p = ctx.params();
        const SimulatedRecording r = start_simulated_recording(ctx, 10.0);
        rate_ = r.sample_rate_hz;
        length_ = r.length;
        rng_.seed(r.seed);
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
