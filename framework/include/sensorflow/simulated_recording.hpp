// What every simulator source shares: sample rate, length (duration or sample count), unit,
// stream name and seed. Simulator blocks add these parameters to their spec with
// simulator_spec() and read them in start() with start_simulated_recording().
#pragma once

#include "sensorflow/block.hpp"

#include <cmath>
#include <cstdint>
#include <string>

namespace sensorflow {

/// A spec with one output and the shared simulator parameters.
inline BlockSpec simulator_spec(std::string type, std::string doc,
                                std::string output_doc = "simulated signal",
                                double default_rate_hz = 100.0) {
    return BlockSpec(std::move(type), std::move(doc))
        .output("out", std::move(output_doc))
        .param(ParamSpec::real("sample_rate_hz", "sample rate")
                   .in_unit("Hz")
                   .default_to(default_rate_hz)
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

struct SimulatedRecording {
    double sample_rate_hz = 0.0;
    std::uint64_t length = 0;
    std::uint64_t seed = 0;
};

/// Reads the shared parameters (ConfigError at the offending one), declares the output stream
/// and returns them. Without duration_s or samples the recording lasts `default_duration_s`
/// (none: the length is required).
inline SimulatedRecording start_simulated_recording(StartContext& ctx,
                                                    double default_duration_s = 0.0) {
    const Parameters& p = ctx.params();
    SimulatedRecording r;
    r.sample_rate_hz = p.real("sample_rate_hz");
    if (p.has("duration_s") && p.has("samples"))
        p.fail("samples", "give either duration_s or samples, not both");
    if (p.has("samples"))
        r.length = static_cast<std::uint64_t>(p.integer("samples"));
    else if (p.has("duration_s") || default_duration_s > 0)
        r.length = static_cast<std::uint64_t>(std::llround(
            (p.has("duration_s") ? p.real("duration_s") : default_duration_s) * r.sample_rate_hz));
    else
        p.fail("duration_s", "the length of the simulated recording is not given",
               "add duration_s = ... (seconds) or samples = ...");
    if (r.length == 0) p.fail("duration_s", "the recording would have no sample");
    r.seed = static_cast<std::uint64_t>(p.integer("seed"));
    StreamInfo& out = ctx.output(0);
    out.sample_rate_hz = r.sample_rate_hz;
    out.unit = p.string("unit");
    out.name = p.string("name").empty() ? ctx.instance_name() : p.string("name");
    out.length = r.length;
    return r;
}

} // namespace sensorflow
