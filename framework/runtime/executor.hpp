// Runs a plan: one thread, blocks in topological order, chunks of at most chunk_size samples.
// Every output port has one buffer that all its consumers read in place (zero-copy fan-out);
// buffers hold at most two chunks, so memory is bounded by chunk size x edges whatever the
// recording's length. When a branch must wait for a block that holds its output back (a
// zero-phase filter joined with its own input), the waiting buffer spills to a scratch file. The
// partition into chunks never changes the numbers a correct block computes, so results are
// bit-identical for any chunk size.
#pragma once

#include "runtime/latency.hpp"
#include "runtime/missing_data.hpp"
#include "runtime/plan.hpp"

#include <atomic>
#include <functional>
#include <optional>

namespace sensorflow::runtime {

struct BlockReport {
    std::string block;
    std::string type;
    std::vector<Figure> figures;
    std::vector<std::string> lines;
};

struct RunResult {
    std::vector<BlockReport> reports; ///< in execution order, blocks that reported anything
    std::uint64_t source_samples = 0; ///< samples produced by all sources together
    /// Every block input that met missing samples, in execution order (also as figures
    /// "port.missing_samples" etc. in the block's report).
    std::vector<MissingDataReport> missing;
    /// What the runtime did that a user should know (a branch spilled to disk), one line each.
    std::vector<std::string> notes;
    /// ExecutionHooks::measure_latency: per block, from a source's hand-over to the block's end.
    std::vector<LatencyReport> latency;
    /// A stop request ended a live graph's inputs; every block then finished and its outputs
    /// were written.
    bool stopped = false;
};

struct ExecutionHooks {
    /// Called every few chunks with samples produced by the sources so far and, when every
    /// source knows its length, the total.
    std::function<void(std::uint64_t done, std::optional<std::uint64_t> total)> progress;
    /// Checked between chunks; when set, the run stops with an Interrupted error, or, in a live
    /// graph (Plan::live), its sources end and the run finishes normally (RunResult::stopped).
    const std::atomic<bool>* stop = nullptr;
    /// Measure every block's latency (RunResult::latency): `sensorflow run --realtime`.
    bool measure_latency = false;
};

class Interrupted : public Error {
public:
    Interrupted()
        : Error("interrupted") {}
};

/// Failure while running, already prefixed with the failing block's name and type.
class RunError : public Error {
public:
    using Error::Error;
};

RunResult execute(Plan& plan, const ExecutionHooks& hooks = {});

} // namespace sensorflow::runtime
