// The missing-data contract. A missing sample is a NaN in the stream, whatever made it (an empty
// CSV cell, a dropout, a block that had nothing to say there). Every block's spec declares what it
// does with missing input samples (BlockSpec::on_missing); `describe` and the plan show it, and
// the runtime counts and reports the missing samples each block met.
//
// Why a NaN and not a separate flag stream: a flag would double the memory traffic of every edge
// and of every kernel that never meets a gap, and would have to be carried through every block by
// hand; a NaN is carried by the arithmetic itself, is what numpy, pandas and MATLAB users already
// use, and costs one comparison to test. The price is that a NaN computed from valid inputs
// (0 / 0) is also "missing": the runtime reports it like any other, so it is never silent.
//
// The rule every recursive block follows: a missing sample never poisons a state for the rest of
// the run. `split_at_restarts` is the SDK's tool for it.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace sensorflow {

/// The value a block writes for a sample it cannot give.
inline constexpr double missing_sample = std::numeric_limits<double>::quiet_NaN();

inline bool is_missing(double v) {
    return std::isnan(v);
}

/// True when any sample of `data` is missing. Four samples per step in two SSE2-sized vectors
/// (GCC vector extensions; a plain loop over isnan is not vectorized), so checking a chunk costs a
/// small fraction of any filter run over it.
inline bool any_missing(std::span<const double> data) {
    using Doubles = double __attribute__((vector_size(16)));
    using Masks = long long __attribute__((vector_size(16)));
    Masks found_a = {}, found_b = {};
    std::size_t i = 0;
    for (; i + 4 <= data.size(); i += 4) {
        Doubles a, b;
        std::memcpy(&a, data.data() + i, sizeof a);
        std::memcpy(&b, data.data() + i + 2, sizeof b);
        found_a |= a != a;
        found_b |= b != b;
    }
    const Masks found = found_a | found_b;
    bool any = (found[0] | found[1]) != 0;
    for (; i < data.size(); ++i) any = any || is_missing(data[i]);
    return any;
}

/// What a block does with missing input samples. The block implements its own policy (the one
/// its spec declares); `hold` and `fail` the runtime applies to any block's inputs when a graph
/// asks for them with the parameter `on_missing`.
enum class MissingPolicy {
    undeclared, ///< the block's spec says nothing (a plugin written before the contract)
    propagate,  ///< stateless: the output is missing exactly where an input is, valid elsewhere
    restart,    ///< recursive state: output missing while the input is; the state restarts from
                ///< the next valid sample (from its steady state when the block has one)
    skip,       ///< the sample is left out: an estimator only predicts there (and says how
                ///< often), a sink leaves it out of its result and counts it
    bridge,     ///< the block computes across the gap from the valid samples on both sides
    hold,       ///< runtime: each missing input sample is replaced by the last valid one
    fail,       ///< runtime: the first missing input sample stops the run, with its location
};

inline const char* missing_policy_name(MissingPolicy p) {
    switch (p) {
    case MissingPolicy::undeclared:
        return "undeclared";
    case MissingPolicy::propagate:
        return "propagate";
    case MissingPolicy::restart:
        return "restart";
    case MissingPolicy::skip:
        return "skip";
    case MissingPolicy::bridge:
        return "bridge";
    case MissingPolicy::hold:
        return "hold";
    case MissingPolicy::fail:
        return "fail";
    }
    return "?";
}

inline std::optional<MissingPolicy> parse_missing_policy(std::string_view name) {
    for (MissingPolicy p :
         {MissingPolicy::undeclared, MissingPolicy::propagate, MissingPolicy::restart,
          MissingPolicy::skip, MissingPolicy::bridge, MissingPolicy::hold, MissingPolicy::fail})
        if (name == missing_policy_name(p)) return p;
    return std::nullopt;
}

/// A block's declaration: its policy and one sentence saying exactly what it does (what the
/// outputs are during and after a gap, how long it takes to settle).
struct MissingData {
    MissingPolicy policy = MissingPolicy::undeclared;
    std::string doc;
};

/// Cuts a span of input at its restart points (the first valid sample after missing ones) and
/// calls `piece(begin, end, restart)` for consecutive pieces covering [0, in.size()). `restart`
/// is true when in[begin] is a restart point: the caller resets its state from in[begin] before
/// processing the piece. Samples inside a piece may be missing only at its end (a piece ends
/// where the next restart begins), so a filter that runs over them produces missing outputs
/// there and the reset discards its poisoned state. `after_missing` carries "the last sample
/// seen was missing" from one call to the next; start it false.
///
/// The pieces depend only on the samples, never on how the stream is cut into spans, so a block
/// that uses this stays bit-identical for any chunk size.
template <class Piece>
void split_at_restarts(std::span<const double> in, bool& after_missing, Piece&& piece) {
    std::size_t begin = 0;
    bool restart = false;
    bool previous_missing = after_missing;
    for (std::size_t i = 0; i < in.size(); ++i) {
        const bool missing = is_missing(in[i]);
        if (!missing && previous_missing) {
            if (i > begin) piece(begin, i, restart);
            begin = i;
            restart = true;
        }
        previous_missing = missing;
    }
    if (begin < in.size()) piece(begin, in.size(), restart);
    after_missing = previous_missing;
}

} // namespace sensorflow
