#include "runtime/elementwise_fusion.hpp"

#include <sensorflow/missing.hpp>

#include <algorithm>
#include <array>
#include <cstring>
#include <utility>

namespace sensorflow::runtime {

namespace {

using Kind = ElementwiseStep::Kind;

// The fused pass keeps a batch of samples in registers while every step runs on it: pairs of
// doubles (SSE2, the x86-64 baseline; other targets lower them to what they have), 8 pairs, so
// that a step's dispatch is paid once per 16 samples and the batch fits the 16 vector registers.
using Pair = double __attribute__((vector_size(16)));
using PairMask = long long __attribute__((vector_size(16)));
constexpr std::size_t batch = 16; // samples: 8 pairs

Pair load(const double* p) {
    Pair v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
void store(double* p, Pair v) {
    std::memcpy(p, &v, sizeof v);
}
Pair splat(double x) {
    return Pair{x, x};
}

bool is_binary_input(const FusedOperation& op) {
    return op.step.binary();
}

// One step on one sample: the arithmetic of the block's process(), operation for operation.
double apply(const FusedOperation& op, double v, double e, std::uint64_t& clamped) {
    const ElementwiseStep& s = op.step;
    switch (s.kind) {
    case Kind::scale:
        return s.a * v;
    case Kind::shift:
        return v + s.a;
    case Kind::affine:
        return s.a * v + s.b;
    case Kind::polynomial: {
        const double x = v - s.a;
        double y = 0.0;
        for (std::size_t i = s.coefficients.size(); i-- > 0;) y = y * x + s.coefficients[i];
        return y;
    }
    case Kind::clamp:
        clamped += v < s.a || v > s.b;
        return v < s.a ? s.a : (v > s.b ? s.b : v);
    case Kind::add:
        return op.operand_first ? e + v : v + e;
    case Kind::subtract:
        return op.operand_first ? e - v : v - e;
    case Kind::multiply:
        return op.operand_first ? e * v : v * e;
    }
    return v;
}

// A batch as eight named values, never an array: an array indexed in a loop lives in memory,
// and every step would then load and store it.
struct Batch {
    Pair p0, p1, p2, p3, p4, p5, p6, p7;
};

// f(pair, offset of its first sample in the batch) on each pair.
template <class F>
[[gnu::always_inline]] inline void each(Batch& b, F&& f) {
    b.p0 = f(b.p0, 0);
    b.p1 = f(b.p1, 2);
    b.p2 = f(b.p2, 4);
    b.p3 = f(b.p3, 6);
    b.p4 = f(b.p4, 8);
    b.p5 = f(b.p5, 10);
    b.p6 = f(b.p6, 12);
    b.p7 = f(b.p7, 14);
}

// One step on a batch in registers, as apply() on each of its samples.
[[gnu::always_inline]] inline void apply_batch(const FusedOperation& op, Batch& v,
                                               const double* operand, std::uint64_t& clamped) {
    const ElementwiseStep& s = op.step;
    switch (s.kind) {
    case Kind::scale: {
        const Pair a = splat(s.a);
        each(v, [&](Pair x, std::size_t) { return a * x; });
        return;
    }
    case Kind::shift: {
        const Pair a = splat(s.a);
        each(v, [&](Pair x, std::size_t) { return x + a; });
        return;
    }
    case Kind::affine: {
        const Pair a = splat(s.a), b = splat(s.b);
        each(v, [&](Pair x, std::size_t) { return a * x + b; });
        return;
    }
    case Kind::polynomial: {
        const Pair centre = splat(s.a);
        const std::vector<double>& c = s.coefficients;
        each(v, [&](Pair in, std::size_t) {
            const Pair x = in - centre;
            Pair y = splat(0.0);
            for (std::size_t i = c.size(); i-- > 0;) y = y * x + splat(c[i]);
            return y;
        });
        return;
    }
    case Kind::clamp: {
        const Pair lo = splat(s.a), hi = splat(s.b);
        PairMask hits{0, 0};
        each(v, [&](Pair x, std::size_t) {
            const PairMask below = x<lo, above = x> hi;
            hits -= below | above; // a true lane is -1
            return below ? lo : (above ? hi : x);
        });
        clamped += static_cast<std::uint64_t>(hits[0] + hits[1]);
        return;
    }
    case Kind::add:
        if (op.operand_first)
            each(v, [&](Pair x, std::size_t j) { return load(operand + j) + x; });
        else
            each(v, [&](Pair x, std::size_t j) { return x + load(operand + j); });
        return;
    case Kind::subtract:
        if (op.operand_first)
            each(v, [&](Pair x, std::size_t j) { return load(operand + j) - x; });
        else
            each(v, [&](Pair x, std::size_t j) { return x - load(operand + j); });
        return;
    case Kind::multiply:
        if (op.operand_first)
            each(v, [&](Pair x, std::size_t j) { return load(operand + j) * x; });
        else
            each(v, [&](Pair x, std::size_t j) { return x * load(operand + j); });
        return;
    }
}

// Lanes where a sample of the batch may be NaN: the batch's sum is NaN when one sample is (and,
// rarely, when it holds both infinities; the caller then scans the chunk and finds none). Its
// additions go to the adder pipes, which the steps leave half idle.
[[gnu::always_inline]] inline PairMask missing_lanes(const Batch& v) {
    const Pair sum = ((v.p0 + v.p1) + (v.p2 + v.p3)) + ((v.p4 + v.p5) + (v.p6 + v.p7));
    return sum != sum;
}

bool is_affine_class(const FusedOperation& op) {
    return op.step.kind == Kind::scale || op.step.kind == Kind::shift ||
           op.step.kind == Kind::affine;
}

// The most common chain, scales and shifts only (gain, offset, scale_offset, unit_convert), with
// the number of steps known to the compiler: no dispatch, the samples interleaved as a
// hand-written loop has them. Every step is v = m v + s, with m = 1 for a shift and s = -0 for a
// scale: x * 1 and x + (-0) are x exactly, for every x (+0 + -0 is +0, -0 + -0 is -0).
// The pass over a chunk: batches of 16 samples loaded, stepped through by on_batch(batch, i) in
// registers, stored and checked for NaN, then the remaining samples by on_sample(v, i). True
// when an output is missing.
template <class OnBatch, class OnSample>
[[gnu::always_inline]] inline bool pass(const double* head, double* out, std::size_t count,
                                        OnBatch&& on_batch, OnSample&& on_sample) {
    PairMask nan{0, 0};
    std::size_t i = 0;
    for (; i + batch <= count; i += batch) {
        Batch v{};
        each(v, [&](Pair, std::size_t j) { return load(head + i + j); });
        on_batch(v, i);
        each(v, [&](Pair x, std::size_t j) {
            store(out + i + j, x);
            return x;
        });
        nan |= missing_lanes(v);
    }
    bool missing = (nan[0] | nan[1]) != 0;
    for (; i < count; ++i) {
        out[i] = on_sample(head[i], i);
        missing = missing || is_missing(out[i]);
    }
    return missing;
}

// TailScale: the last step is a scale (a gain ending the chain), whose -0 is not added.
template <std::size_t K, bool TailScale>
bool run_affine(std::span<const FusedOperation> operations, const double* head, double* out,
                std::size_t count) {
    Pair m[K], s[K];
    for (std::size_t k = 0; k < K; ++k) {
        const ElementwiseStep& st = operations[k].step;
        m[k] = splat(st.kind == Kind::shift ? 1.0 : st.a);
        s[k] = splat(st.kind == Kind::scale ? -0.0 : st.kind == Kind::shift ? st.a : st.b);
    }
    return pass(
        head, out, count,
        [&](Batch& v, std::size_t) {
            for (std::size_t k = 0; k < K; ++k) {
                each(v, [&](Pair x, std::size_t) { return m[k] * x; });
                if (TailScale && k + 1 == K) break;
                each(v, [&](Pair x, std::size_t) { return x + s[k]; });
            }
        },
        [&](double v, std::size_t) {
            for (std::size_t k = 0; k < K; ++k) {
                v = m[k][0] * v;
                if (TailScale && k + 1 == K) break;
                v = v + s[k][0];
            }
            return v;
        });
}

using AffineKernel = bool (*)(std::span<const FusedOperation>, const double*, double*, std::size_t);
template <bool TailScale, std::size_t... K>
constexpr std::array<AffineKernel, sizeof...(K)> affine_kernels(std::index_sequence<K...>) {
    return {&run_affine<K + 1, TailScale>...};
}
constexpr std::size_t max_affine_steps = 6; // longer chains are dispatched step by step
constexpr auto affine_plain = affine_kernels<false>(std::make_index_sequence<max_affine_steps>{});
constexpr auto affine_tail_scale =
    affine_kernels<true>(std::make_index_sequence<max_affine_steps>{});

} // namespace

bool run_fused(std::span<const FusedOperation> operations, const double* head,
               std::span<const double* const> operands, double* out, std::size_t count) {
    if (operations.size() <= max_affine_steps &&
        std::all_of(operations.begin(), operations.end(), is_affine_class)) {
        const auto& kernels =
            operations.back().step.kind == Kind::scale ? affine_tail_scale : affine_plain;
        return kernels[operations.size() - 1](operations, head, out, count);
    }
    std::vector<std::uint64_t> clamped(operations.size(), 0);
    const bool missing = pass(
        head, out, count,
        [&](Batch& v, std::size_t i) {
            for (std::size_t k = 0; k < operations.size(); ++k) {
                const FusedOperation& op = operations[k];
                const double* operand = is_binary_input(op) ? operands[op.operand] + i : nullptr;
                apply_batch(op, v, operand, clamped[k]);
            }
        },
        [&](double v, std::size_t i) {
            for (std::size_t k = 0; k < operations.size(); ++k) {
                const FusedOperation& op = operations[k];
                v = apply(op, v, is_binary_input(op) ? operands[op.operand][i] : 0.0, clamped[k]);
            }
            return v;
        });
    for (std::size_t k = 0; k < operations.size(); ++k)
        if (operations[k].step.clamped) *operations[k].step.clamped += clamped[k];
    return missing;
}

void run_operation(const FusedOperation& operation, const double* in,
                   std::span<const double* const> operands, double* out, std::size_t count) {
    std::uint64_t clamped = 0;
    const double* operand = is_binary_input(operation) ? operands[operation.operand] : nullptr;
    for (std::size_t i = 0; i < count; ++i)
        out[i] = apply(operation, in[i], operand ? operand[i] : 0.0, clamped);
    // The fused pass has counted this chunk's clamped samples already.
}

namespace {

// The step a planned block runs fused, when it qualifies on its own.
std::optional<ElementwiseStep> fusable_step(const PlannedBlock& b) {
    if (!b.block) return std::nullopt;
    std::optional<ElementwiseStep> step = b.block->elementwise_step();
    if (!step) return std::nullopt;
    const BlockSpec& spec = b.spec();
    const std::size_t inputs = step->binary() ? 2 : 1;
    if (spec.alignment != Alignment::aligned || spec.production != Production::fixed_ratio ||
        b.rate.interpolation != 1 || b.rate.decimation != 1 ||
        b.missing_policy != MissingPolicy::propagate || b.input_edges.size() != inputs ||
        b.output_edges.empty())
        return std::nullopt;
    for (const auto& e : b.input_edges)
        if (!e) return std::nullopt;
    for (std::size_t p = 1; p < b.output_edges.size(); ++p) // only the step's output is read
        if (!b.output_edges[p].empty()) return std::nullopt;
    return step;
}

} // namespace

std::vector<FusedChain> find_fusable_chains(const Plan& plan) {
    const std::size_t n = plan.blocks.size();
    std::vector<std::optional<ElementwiseStep>> steps(n);
    for (std::size_t b = 0; b < n; ++b) steps[b] = fusable_step(plan.blocks[b]);
    // next[b]: the fusable block that alone reads b's output, and through which input.
    std::vector<std::optional<std::size_t>> next(n), previous(n);
    std::vector<std::size_t> entry_port(n, 0);
    for (std::size_t b = 0; b < n; ++b) {
        if (!steps[b] || plan.blocks[b].output_edges[0].size() != 1) continue;
        const PlannedEdge& e = plan.edges[plan.blocks[b].output_edges[0][0]];
        if (!steps[e.to_block] || previous[e.to_block]) continue;
        next[b] = e.to_block;
        previous[e.to_block] = b;
        entry_port[e.to_block] = e.to_port;
    }
    std::vector<FusedChain> chains;
    for (std::size_t b = 0; b < n; ++b) {
        if (!steps[b] || previous[b] || !next[b]) continue; // a chain starts at b
        FusedChain chain;
        for (std::optional<std::size_t> m = b; m; m = next[*m]) {
            const PlannedBlock& member = plan.blocks[*m];
            const std::size_t port = chain.members.empty() ? 0 : entry_port[*m];
            FusedOperation op{*steps[*m]};
            if (chain.members.empty()) chain.head_edge = *member.input_edges[0];
            if (op.step.binary()) {
                // The first member enters at `a`; later ones where the previous one feeds them.
                const std::size_t other = port == 0 ? 1 : 0;
                op.operand = chain.operand_edges.size();
                op.operand_first = port == 1;
                chain.operand_edges.push_back(*member.input_edges[other]);
                if (port == 1) chain.time_from = static_cast<std::ptrdiff_t>(op.operand);
            }
            chain.operations.push_back(std::move(op));
            chain.members.push_back(*m);
        }
        for (const FusedOperation& op : chain.operations) {
            FusedOperation* last = chain.pass.empty() ? nullptr : &chain.pass.back();
            if (last && last->step.kind == Kind::scale && op.step.kind == Kind::shift)
                last->step = ElementwiseStep::of(Kind::affine, last->step.a, op.step.a);
            else
                chain.pass.push_back(op);
        }
        chains.push_back(std::move(chain));
    }
    return chains;
}

std::string chain_text(const Plan& plan, const FusedChain& chain) {
    std::string text;
    for (std::size_t m : chain.members) {
        if (!text.empty()) text += " -> ";
        text += plan.blocks[m].name;
    }
    return text;
}

} // namespace sensorflow::runtime
