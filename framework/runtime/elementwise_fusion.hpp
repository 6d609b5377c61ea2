// Chains of sample-by-sample blocks (gain -> offset -> polynomial ...) run as one pass: each
// sample goes through every step in registers, instead of one pass over memory per block. The
// blocks state their step (Block::elementwise_step); the arithmetic is theirs, in their order,
// so the results are bit-identical to running them apart.
#pragma once

#include "runtime/plan.hpp"

#include <sensorflow/elementwise_step.hpp>

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace sensorflow::runtime {

/// One step of a chain, on the value v carried from the previous one. A two-input step takes its
/// other input from `operand` (an index into the chain's operands); `operand_first` is set when
/// the chain enters at the second input, so that a subtraction is `operand - v`.
struct FusedOperation {
    ElementwiseStep step;
    std::size_t operand = 0;
    bool operand_first = false;
};

/// A chain of planned blocks fused into one pass: the first member reads `head_edge`, each next
/// one reads the previous one's only output, and the last member's outputs are the chain's.
struct FusedChain {
    std::vector<std::size_t> members;       ///< plan block indices, in chain order
    std::size_t head_edge = 0;              ///< the plan edge the first member reads the chain from
    std::vector<std::size_t> operand_edges; ///< the other inputs of two-input members
    std::vector<FusedOperation> operations; ///< one per member
    /// What the fused pass runs: the operations, with a scale followed by a shift taken as one
    /// affine step (the same two roundings), so that each is dispatched once per batch.
    std::vector<FusedOperation> pass;
    /// The chain's timestamps are those of the head (-1) or of an operand: each block's output
    /// carries its first input's times.
    std::ptrdiff_t time_from = -1;
};

/// The chains of two or more blocks a plan can fuse: every member states an elementwise step and
/// is aligned and 1:1, each inner stream is read by the next member only, and a member's further
/// outputs (clip's `saturated`) are unconnected.
std::vector<FusedChain> find_fusable_chains(const Plan& plan);

/// The whole chain on `count` samples, in one pass: out[i] from head[i] and operands[k][i].
/// False when no output is missing (NaN), which the pass sees in registers; true when one may
/// be. Every step maps NaN to NaN, so a missing head sample makes a missing output.
bool run_fused(std::span<const FusedOperation> operations, const double* head,
               std::span<const double* const> operands, double* out, std::size_t count);

/// One operation alone (what its block's process() computes), for the inner streams of a chunk
/// that has missing samples.
void run_operation(const FusedOperation& operation, const double* in,
                   std::span<const double* const> operands, double* out, std::size_t count);

/// "a -> b -> c", for plans and messages.
std::string chain_text(const Plan& plan, const FusedChain& chain);

} // namespace sensorflow::runtime
