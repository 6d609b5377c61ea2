#include "runtime/executor.hpp"

#include "runtime/channel_suffix.hpp"
#include "runtime/context_access.hpp"
#include "runtime/elementwise_fusion.hpp"
#include "runtime/missing_data.hpp"
#include "runtime/output_commit.hpp"
#include "runtime/stale_outputs.hpp"

#include <sensorflow/estimation/spill_file.hpp>

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>
#include <set>
#include <tuple>

namespace sensorflow::runtime {

namespace {

constexpr std::size_t none = std::numeric_limits<std::size_t>::max();

// Debug and sanitizer builds fill output spans with a NaN no arithmetic makes (a signalling NaN
// with a payload) before a block runs, and check that every sample it says it produced was
// written: an unfilled output would otherwise pass uninitialized memory on to the sinks.
#ifndef NDEBUG
constexpr bool check_unwritten_outputs = true;
#else
constexpr bool check_unwritten_outputs = false;
#endif
constexpr std::uint64_t unwritten_bits = 0x7ff4'dead'beef'0001ULL;

bool unwritten(double v) {
    return std::bit_cast<std::uint64_t>(v) == unwritten_bits;
}

// Allocates without zero-filling: a buffer's samples are always written before they are read,
// and untouched pages then cost no page fault (a linear chain only ever uses the first chunk
// of each buffer's two).
template <class T>
struct UninitializedAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = UninitializedAllocator<U>;
    };
    UninitializedAllocator() = default;
    template <class U>
    UninitializedAllocator(const UninitializedAllocator<U>&) noexcept {}
    template <class U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};
using SampleVector = std::vector<double, UninitializedAllocator<double>>;

// One output port's samples (and timestamps, for irregular streams). Positions are indices in
// the stream; data[0] holds sample `base`. Samples before `base` that a reader has not read yet
// are in `spill` (records of sample and, when timed, time), from position `spill_first` on.
struct PortBuffer {
    SampleVector data, time;
    bool timed = false;
    std::uint64_t base = 0;
    std::size_t size = 0;
    std::unique_ptr<estimation::SpillFile> spill;
    std::uint64_t spill_first = 0, spilled = 0;
    bool ended = false;
    std::vector<std::size_t> readers; // edge indices
    std::size_t block = 0, port = 0;  // who writes it
    GapTracker gaps{StreamInfo{}};
    /// Its only reader, a fused chain, counts its missing samples (it scans a chunk only when
    /// its own output has one: a missing input sample makes a missing output), instead of a
    /// pass over each chunk here.
    bool counted_by_reader = false;

    std::uint64_t end_position() const { return base + size; }
};

// What a reader is given: a span into the buffer, or, for a reader behind the buffer's memory,
// into its own window loaded from the spill file.
struct InputWindow {
    std::span<const double> data, time;
};

struct EdgeCache {
    SampleVector data, time, records;
};

struct Node {
    PlannedBlock* planned = nullptr;
    ProcessContext ctx;
    std::vector<std::size_t> outputs;          // buffer index per output port
    std::vector<std::size_t> input_edges;      // edge index per input port, or none
    std::vector<std::uint64_t> produced_total; // per output port
    std::uint64_t consumed_total = 0;          // aligned inputs: per input, all equal
    std::vector<double> held;                  // on_missing = "hold": last valid input, per port
    std::vector<SampleVector> held_scratch;    // the input with its gaps filled, per port
    bool end_delivered = false;
    bool done = false;
    std::size_t chain = none; ///< the fused chain this block is the last member of
    bool absorbed = false;    ///< an earlier member of a fused chain: never stepped itself
};

// A fused chain as the executor runs it (elementwise_fusion.hpp). Its inner streams have
// buffers that hold no samples: only their missing samples are tracked, which is what they are
// reported for.
struct ChainRun {
    FusedChain chain;
    std::vector<std::size_t> inner; ///< the inner streams' buffers, in chain order
    std::vector<const double*> operands;
};

class Executor {
public:
    Executor(Plan& plan, const ExecutionHooks& hooks)
        : plan_(plan)
        , hooks_(hooks) {
        chunk_ = plan.chunk_size;
        read_pos_.assign(plan.edges.size(), 0);
        nodes_.resize(plan.blocks.size());
        for (std::size_t b = 0; b < plan.blocks.size(); ++b) {
            PlannedBlock& pb = plan.blocks[b];
            Node& n = nodes_[b];
            n.planned = &pb;
            ContextAccess::size(n.ctx, pb.input_first, pb.output_first);
            n.produced_total.assign(pb.output_ports.size(), 0);
            for (std::size_t p = 0; p < pb.output_ports.size(); ++p) {
                PortBuffer buf;
                const std::size_t capacity =
                    2 * chunk_ * std::max<std::size_t>(1, pb.rate.interpolation);
                buf.data.resize(capacity);
                buf.timed = !pb.outputs[p].is_uniform();
                if (buf.timed) buf.time.resize(capacity);
                buf.readers = pb.output_edges[p];
                buf.block = b;
                buf.port = p;
                buf.gaps = GapTracker(pb.outputs[p]);
                n.outputs.push_back(buffers_.size());
                buffers_.push_back(std::move(buf));
            }
            for (const auto& e : pb.input_edges) n.input_edges.push_back(e ? *e : none);
            if (pb.missing_policy == MissingPolicy::hold) {
                n.held.assign(pb.input_ports.size(), missing_sample);
                n.held_scratch.resize(pb.input_ports.size());
            }
            if (pb.input_ports.empty()) {
                sources_.push_back(b);
                const auto& len = pb.outputs.empty() ? std::nullopt : pb.outputs.front().length;
                if (len && total_known_)
                    total_ += *len;
                else
                    total_known_ = false;
            }
        }
        if (hooks.measure_latency) latency_.enable(buffers_.size(), nodes_.size());
        edge_cache_.resize(plan.edges.size());
        edge_buffer_.resize(plan.edges.size());
        for (std::size_t e = 0; e < plan.edges.size(); ++e)
            edge_buffer_[e] = nodes_[plan.edges[e].from_block].outputs[plan.edges[e].from_port];
        // Latency is measured block by block, so such runs keep every block apart.
        if (plan.fuse && !hooks.measure_latency) fuse_chains();
    }

    RunResult run() {
        result_.notes = remove_stale_temporaries(plan_);
        std::size_t remaining = 0;
        for (const Node& n : nodes_) remaining += !n.absorbed;
        std::size_t rounds = 0;
        while (remaining > 0) {
            if (hooks_.stop && hooks_.stop->load(std::memory_order_relaxed) && !result_.stopped) {
                if (!plan_.live) throw Interrupted();
                remaining -= end_sources(); // a live run keeps what it has: the rest finishes
            }
            bool progress = false;
            for (std::size_t b = 0; b < nodes_.size(); ++b) {
                if (nodes_[b].done || nodes_[b].absorbed) continue;
                progress = step(b) || progress;
                if (nodes_[b].done) --remaining;
            }
            // A live source may have had nothing yet: that is waiting, not a stall.
            if (!progress && remaining > 0 && !live_source_waiting() && !spill_waiting_branch())
                stalled();
            // A live graph's rounds wait for data: it reports every round.
            if (hooks_.progress && (++rounds % 16 == 0 || remaining == 0 || plan_.live))
                hooks_.progress(result_.source_samples,
                                total_known_ ? std::optional(total_) : std::nullopt);
        }
        report_missing_data();
        report_spills();
        if (latency_.enabled()) {
            std::vector<std::string> names;
            for (const Node& n : nodes_) names.push_back(n.planned->name);
            result_.latency = latency_.reports(names);
        }
        // Every block finished: only now do outputs appear under their names.
        publish_outputs(published_);
        return std::move(result_);
    }

private:
    PortBuffer& input_buffer(std::size_t edge) { return buffers_[edge_buffer_[edge]]; }
    std::size_t available(std::size_t edge) {
        return static_cast<std::size_t>(input_buffer(edge).end_position() - read_pos_[edge]);
    }
    // Samples a reader can be given in one span: the spilled ones and those in memory are apart.
    std::size_t contiguous(std::size_t edge) {
        const PortBuffer& buf = input_buffer(edge);
        const std::uint64_t pos = read_pos_[edge];
        return static_cast<std::size_t>((pos < buf.base ? buf.base : buf.end_position()) - pos);
    }

    InputWindow input_window(std::size_t edge, std::size_t count) {
        PortBuffer& in = input_buffer(edge);
        const std::uint64_t pos = read_pos_[edge];
        if (pos >= in.base) {
            const std::size_t offset = static_cast<std::size_t>(pos - in.base);
            return {std::span<const double>(in.data.data() + offset, count),
                    in.timed ? std::span<const double>(in.time.data() + offset, count)
                             : std::span<const double>()};
        }
        EdgeCache& cache = edge_cache_[edge];
        const std::size_t width = in.timed ? 2 : 1;
        cache.records.resize(count * width);
        in.spill->read(static_cast<std::size_t>(pos - in.spill_first), count, cache.records.data());
        cache.data.resize(count);
        if (in.timed) cache.time.resize(count);
        for (std::size_t i = 0; i < count; ++i) {
            cache.data[i] = cache.records[i * width];
            if (in.timed) cache.time[i] = cache.records[i * width + 1];
        }
        return {std::span<const double>(cache.data.data(), count),
                in.timed ? std::span<const double>(cache.time.data(), count)
                         : std::span<const double>()};
    }

    // Drops samples every reader has passed, then returns the free space.
    std::size_t make_room(PortBuffer& buf) {
        std::uint64_t keep_from = buf.end_position();
        for (std::size_t edge : buf.readers) keep_from = std::min(keep_from, read_pos_[edge]);
        const std::size_t drop =
            keep_from > buf.base ? static_cast<std::size_t>(keep_from - buf.base) : 0;
        if (latency_.enabled())
            latency_.trim(static_cast<std::size_t>(&buf - buffers_.data()), keep_from);
        if (drop > 0) {
            const std::size_t left = buf.size - drop;
            if (left > 0) {
                std::memmove(buf.data.data(), buf.data.data() + drop, left * sizeof(double));
                if (buf.timed)
                    std::memmove(buf.time.data(), buf.time.data() + drop, left * sizeof(double));
            }
            buf.base += drop;
            buf.size = left;
        }
        return buf.data.size() - buf.size;
    }

    // Output samples a fixed-ratio block writes for `n` more inputs after `consumed` so far:
    // decimation keeps input samples 0, D, 2D, ...; interpolation writes U per input.
    static std::size_t fixed_output_count(const RateChange& r, std::uint64_t consumed,
                                          std::size_t n) {
        const std::uint64_t d = r.decimation, u = r.interpolation;
        const std::uint64_t before = (consumed * u + d - 1) / d,
                            after = ((consumed + n) * u + d - 1) / d;
        return static_cast<std::size_t>(after - before);
    }
    static std::size_t max_inputs_for(const RateChange& r, std::uint64_t consumed,
                                      std::size_t room) {
        if (r.decimation == 1) return room / r.interpolation;
        const std::uint64_t d = r.decimation;
        const std::uint64_t limit = ((consumed + d - 1) / d + room) * d;
        return static_cast<std::size_t>(limit - consumed);
    }

    bool step(std::size_t b) {
        Node& n = nodes_[b];
        const BlockSpec& spec = n.planned->spec();
        try {
            if (n.chain != none) return step_chain(n);
            if (nobody_listens(n)) { // e.g. its consumer ended with a shorter input
                finish(n);
                return true;
            }
            if (n.input_edges.empty()) return step_source(n);
            if (spec.alignment == Alignment::independent) return step_independent(n);
            return step_aligned(n);
        } catch (const Interrupted&) {
            throw;
        } catch (const RunError&) {
            throw;
        } catch (const std::exception& e) {
            throw RunError("block '" + n.planned->name + "' (" + spec.type + "): " + e.what());
        }
    }

    // Room on every output, or `chunk_` for a block without outputs.
    std::size_t output_room(Node& n) {
        std::size_t room = n.outputs.empty() ? std::numeric_limits<std::size_t>::max() : chunk_ * 2;
        for (std::size_t buf : n.outputs) room = std::min(room, make_room(buffers_[buf]));
        return room;
    }

    void bind_outputs(Node& n, std::size_t count, bool variable) {
        for (std::size_t p = 0; p < n.outputs.size(); ++p) {
            PortBuffer& buf = buffers_[n.outputs[p]];
            std::span<double> data(buf.data.data() + buf.size, count);
            std::span<double> time = buf.timed
                                         ? std::span<double>(buf.time.data() + buf.size, count)
                                         : std::span<double>();
            ContextAccess::set_output(n.ctx, p, data, time, buf.end_position(),
                                      variable ? 0 : count);
            if constexpr (check_unwritten_outputs)
                std::fill(data.begin(), data.end(), std::bit_cast<double>(unwritten_bits));
        }
    }

    static std::size_t first_channel(const Node& n, std::size_t channel) {
        const auto& first = n.planned->output_first;
        return *(std::upper_bound(first.begin(), first.end(), channel) - 1);
    }

    void commit_outputs(Node& n, std::size_t capacity) {
        for (std::size_t p = 0; p < n.outputs.size(); ++p) {
            const std::size_t count = ContextAccess::produced(n.ctx, p);
            if (count > capacity)
                throw Error("produced " + std::to_string(count) + " samples into room for " +
                            std::to_string(capacity) + " (plugin error)");
            PortBuffer& buf = buffers_[n.outputs[p]];
            if constexpr (check_unwritten_outputs)
                for (std::size_t i = 0; i < count; ++i)
                    if (unwritten(buf.data[buf.size + i]))
                        throw Error("output '" + n.planned->output_ports[p].name + "' sample " +
                                    std::to_string(buf.end_position() + i) +
                                    " was never written, though the block produced " +
                                    std::to_string(count) + " samples (plugin error)");
            // A multichannel port's channels share the timestamps the block wrote to its first.
            const std::size_t first = first_channel(n, p);
            if (buf.timed && first != p)
                std::copy_n(ContextAccess::out_channel_time(n.ctx, first).data(), count,
                            buf.time.data() + buf.size);
            if (buf.counted_by_reader) {
                // its reader counts it
            } else if (ContextAccess::no_missing(n.ctx, p)) {
                if constexpr (check_unwritten_outputs)
                    if (any_missing(std::span<const double>(buf.data.data() + buf.size, count)))
                        throw Error("output '" + n.planned->output_ports[p].name +
                                    "' has a missing sample though the block said it had none "
                                    "(plugin error)");
                buf.gaps.scan_valid(buf.timed
                                        ? std::span<const double>(buf.time.data() + buf.size, count)
                                        : std::span<const double>(),
                                    buf.end_position());
            } else {
                track_missing(buf, count);
            }
            buf.size += count;
            n.produced_total[p] += count;
        }
    }

    bool step_source(Node& n) {
        const std::size_t room = std::min(output_room(n), chunk_);
        if (room == 0) return false;
        bind_outputs(n, room, true);
        ContextAccess::clear_finished(n.ctx);
        ContextAccess::set_end_of_input(n.ctx, false);
        n.planned->block->process(n.ctx);
        const std::vector<std::uint64_t> before =
            latency_.enabled() ? output_positions(n) : std::vector<std::uint64_t>();
        commit_outputs(n, room);
        if (latency_.enabled()) { // the samples arrive now, as the source hands them over
            const auto now = LatencyTracker::Clock::now();
            for (std::size_t p = 0; p < n.outputs.size(); ++p)
                if (buffers_[n.outputs[p]].end_position() > before[p])
                    latency_.stamp(n.outputs[p], before[p], now);
        }
        std::size_t produced = 0;
        for (std::size_t p = 0; p < n.outputs.size(); ++p)
            produced = std::max(produced, ContextAccess::produced(n.ctx, p));
        result_.source_samples += produced;
        if (ContextAccess::stream_finished(n.ctx)) {
            finish(n);
            return true;
        }
        return produced > 0;
    }

    bool step_aligned(Node& n) {
        const BlockSpec& spec = n.planned->spec();
        const bool variable = spec.production == Production::variable;
        std::size_t avail = std::numeric_limits<std::size_t>::max();
        for (std::size_t edge : n.input_edges)
            if (edge != none) avail = std::min(avail, contiguous(edge));
        std::size_t count = std::min(avail, chunk_);
        const std::size_t room = output_room(n);
        std::size_t out_count = 0;
        if (variable) {
            if (room == 0 && !n.outputs.empty()) return false;
            out_count = n.outputs.empty() ? 0 : std::min(room, 2 * chunk_);
        } else if (n.planned->rate.interpolation == 1 && n.planned->rate.decimation == 1) {
            count = std::min(count, room); // 1:1, the common case: no divisions
            out_count = count;
        } else {
            count = std::min(count, max_inputs_for(n.planned->rate, n.consumed_total, room));
            out_count = fixed_output_count(n.planned->rate, n.consumed_total, count);
        }
        bool end = false;
        for (std::size_t edge : n.input_edges)
            if (edge != none && input_buffer(edge).ended && available(edge) == count) end = true;

        if (n.end_delivered) { // a variable block draining after its input ended
            count = 0;
            end = true;
        } else if (count == 0 && !end) {
            return false;
        } else if (count == 0 && end && !variable) {
            finish(n);
            return true;
        }

        for (std::size_t p = 0; p < n.input_edges.size(); ++p) {
            const std::size_t edge = n.input_edges[p];
            if (edge == none) {
                ContextAccess::set_input(n.ctx, p, {}, {}, 0, true);
                continue;
            }
            const InputWindow w = input_window(edge, count);
            const std::span<const double> data =
                apply_input_policy(n, p, w.data, w.time, read_pos_[edge]);
            ContextAccess::set_input(n.ctx, p, data, w.time, read_pos_[edge], end);
        }
        bind_outputs(n, out_count, variable);
        ContextAccess::set_end_of_input(n.ctx, end);
        ContextAccess::clear_finished(n.ctx);
        const auto arrived = latency_.enabled() && count > 0 ? oldest_arrival(n) : std::nullopt;
        n.planned->block->process(n.ctx);
        remember_held(n);
        if (!variable) carry_timestamps(n, count, out_count);
        const std::vector<std::uint64_t> before =
            arrived ? output_positions(n) : std::vector<std::uint64_t>();
        commit_outputs(n, out_count);
        record_latency(static_cast<std::size_t>(&n - nodes_.data()), arrived, before);
        for (std::size_t edge : n.input_edges)
            if (edge != none) read_pos_[edge] += count;
        n.consumed_total += count;

        std::size_t produced = 0;
        for (std::size_t p = 0; p < n.outputs.size(); ++p)
            produced += ContextAccess::produced(n.ctx, p);
        if (!end) return true;
        if (!variable || ContextAccess::stream_finished(n.ctx) ||
            (n.end_delivered && produced == 0)) {
            finish(n);
            return true;
        }
        n.end_delivered = true;
        return true;
    }

    bool step_independent(Node& n) {
        const std::size_t room = output_room(n);
        if (room == 0 && !n.outputs.empty()) return false;
        const std::size_t out_count = n.outputs.empty() ? 0 : std::min(room, 2 * chunk_);
        bool all_ended = true, any_data = false;
        std::vector<std::size_t>& given = given_scratch_;
        given.assign(n.input_edges.size(), 0);
        for (std::size_t p = 0; p < n.input_edges.size(); ++p) {
            const std::size_t edge = n.input_edges[p];
            if (edge == none) {
                ContextAccess::set_input(n.ctx, p, {}, {}, 0, true);
                continue;
            }
            PortBuffer& in = input_buffer(edge);
            const std::size_t avail = available(edge);
            const std::size_t count = std::min(contiguous(edge), chunk_);
            const bool ended = in.ended && avail == count;
            all_ended = all_ended && ended;
            any_data = any_data || count > 0;
            given[p] = count;
            const InputWindow w = input_window(edge, count);
            const std::span<const double> data =
                apply_input_policy(n, p, w.data, w.time, read_pos_[edge]);
            ContextAccess::set_input(n.ctx, p, data, w.time, read_pos_[edge], ended);
        }
        if (!any_data && !all_ended) return false;
        bind_outputs(n, out_count, true);
        ContextAccess::set_end_of_input(n.ctx, all_ended);
        ContextAccess::clear_finished(n.ctx);
        const auto arrived = latency_.enabled() && any_data ? oldest_arrival(n) : std::nullopt;
        n.planned->block->process(n.ctx);
        remember_held(n);
        const std::vector<std::uint64_t> before =
            arrived ? output_positions(n) : std::vector<std::uint64_t>();
        commit_outputs(n, out_count);
        record_latency(static_cast<std::size_t>(&n - nodes_.data()), arrived, before);
        std::size_t consumed = 0, produced = 0;
        for (std::size_t p = 0; p < n.input_edges.size(); ++p) {
            const std::size_t edge = n.input_edges[p];
            if (edge == none) continue;
            const std::size_t c = ContextAccess::consumed(n.ctx, p);
            if (c > given[p]) throw Error("consumed more input than it was given (plugin error)");
            read_pos_[edge] += c;
            consumed += c;
        }
        for (std::size_t p = 0; p < n.outputs.size(); ++p)
            produced += ContextAccess::produced(n.ctx, p);
        if (ContextAccess::stream_finished(n.ctx)) {
            finish(n);
            return true;
        }
        if (all_ended && consumed == 0 && produced == 0) {
            bool everything_used = true;
            for (std::size_t p = 0; p < n.input_edges.size(); ++p)
                everything_used = everything_used && (n.input_edges[p] == none || given[p] == 0);
            if (everything_used) {
                finish(n);
                return true;
            }
        }
        return consumed > 0 || produced > 0;
    }

    void fuse_chains() {
        for (FusedChain& chain : find_fusable_chains(plan_)) {
            ChainRun run;
            for (std::size_t k = 0; k + 1 < chain.members.size(); ++k) {
                nodes_[chain.members[k]].absorbed = true;
                run.inner.push_back(nodes_[chain.members[k]].outputs[0]);
            }
            run.operands.resize(chain.operand_edges.size());
            PortBuffer& head = input_buffer(chain.head_edge);
            // A strict run stops at the first missing sample in the writer's order.
            head.counted_by_reader =
                head.readers.size() == 1 && !head.spill && !plan_.strict_missing;
            nodes_[chain.members.back()].chain = chains_.size();
            run.chain = std::move(chain);
            chains_.push_back(std::move(run));
        }
    }

    // A fused chain's step: its inputs are the head and the operands, its outputs the last
    // member's. As a block's step_aligned, minus what the members cannot need (policies, rate
    // changes, variable production).
    bool step_chain(Node& n) {
        ChainRun& run = chains_[n.chain];
        const FusedChain& chain = run.chain;
        if (nobody_listens(n)) {
            finish_chain(run);
            return true;
        }
        std::size_t count = std::min(contiguous(chain.head_edge), chunk_);
        for (std::size_t edge : chain.operand_edges) count = std::min(count, contiguous(edge));
        count = std::min(count, output_room(n));
        bool end = input_buffer(chain.head_edge).ended && available(chain.head_edge) == count;
        for (std::size_t edge : chain.operand_edges)
            end = end || (input_buffer(edge).ended && available(edge) == count);
        if (count == 0) {
            if (!end) return false;
            finish_chain(run);
            return true;
        }
        const InputWindow head = input_window(chain.head_edge, count);
        std::span<const double> time = head.time;
        for (std::size_t k = 0; k < chain.operand_edges.size(); ++k) {
            const InputWindow w = input_window(chain.operand_edges[k], count);
            run.operands[k] = w.data.data();
            if (chain.time_from == static_cast<std::ptrdiff_t>(k)) time = w.time;
        }
        PortBuffer& out = buffers_[n.outputs[0]];
        const bool missing = run_fused(chain.pass, head.data.data(), run.operands,
                                       out.data.data() + out.size, count);
        PortBuffer& head_buffer = input_buffer(chain.head_edge);
        if (head_buffer.counted_by_reader) { // a missing head sample makes a missing output
            if (missing)
                track_missing(head_buffer, head.data, head.time, read_pos_[chain.head_edge]);
            else
                head_buffer.gaps.scan_valid(head.time, read_pos_[chain.head_edge]);
        }
        if (out.timed) std::copy_n(time.data(), count, out.time.data() + out.size);
        bool inner_open = false;
        for (std::size_t buf : run.inner) inner_open = inner_open || buffers_[buf].gaps.open();
        // Every step maps NaN to NaN: with no missing sample at the end of the chain, none of
        // its inner streams had one. They are counted first, as the blocks run apart would be,
        // so that a strict run names the first stream with a missing sample.
        if (missing || inner_open) track_inner_streams(run, head, n.consumed_total, count);
        if (missing)
            track_missing(out, count);
        else
            out.gaps.scan_valid(out.timed
                                    ? std::span<const double>(out.time.data() + out.size, count)
                                    : std::span<const double>(),
                                out.end_position());
        out.size += count;
        n.produced_total[0] += count;
        read_pos_[chain.head_edge] += count;
        for (std::size_t edge : chain.operand_edges) read_pos_[edge] += count;
        n.consumed_total += count;
        if (end) finish_chain(run);
        return true;
    }

    // The inner streams of a chunk, computed step by step into their (otherwise empty) buffers
    // and counted there.
    void track_inner_streams(ChainRun& run, const InputWindow& head, std::uint64_t position,
                             std::size_t count) {
        const FusedChain& chain = run.chain;
        const double* in = head.data.data();
        std::span<const double> time = head.time;
        for (std::size_t k = 0; k < run.inner.size(); ++k) {
            const FusedOperation& op = chain.operations[k];
            PortBuffer& inner = buffers_[run.inner[k]];
            if (op.step.binary() && op.operand_first)
                time = input_window(chain.operand_edges[op.operand], count).time;
            inner.base = position;
            run_operation(op, in, run.operands, inner.data.data(), count);
            if (inner.timed) std::copy_n(time.data(), count, inner.time.data());
            track_missing(inner, count);
            in = inner.data.data();
        }
    }

    void finish_chain(ChainRun& run) {
        // What the chain leaves unread of a stream it counts is counted as its writer would.
        const std::size_t edge = run.chain.head_edge;
        if (input_buffer(edge).counted_by_reader)
            while (available(edge) > 0) {
                const std::size_t count = std::min(contiguous(edge), chunk_);
                const InputWindow w = input_window(edge, count);
                track_missing(input_buffer(edge), w.data, w.time, read_pos_[edge]);
                read_pos_[edge] += count;
            }
        for (std::size_t m : run.chain.members) finish(nodes_[m]);
    }

    // Fixed-ratio blocks on irregular streams: their outputs take the first input's timestamps
    // (every D-th one when decimating).
    void carry_timestamps(Node& n, std::size_t count, std::size_t out_count) {
        std::span<const double> source;
        for (std::size_t p = 0; p < n.input_edges.size() && source.empty(); ++p)
            if (n.input_edges[p] != none) source = ContextAccess::in_channel_time(n.ctx, p);
        if (source.empty()) return;
        const std::uint32_t d = n.planned->rate.decimation;
        for (std::size_t p = 0; p < n.outputs.size(); ++p) {
            std::span<double> out = ContextAccess::out_channel_time(n.ctx, p);
            if (out.empty()) continue;
            std::size_t j = 0;
            for (std::size_t i = 0; i < count && j < out_count; ++i)
                if ((n.consumed_total + i) % d == 0) out[j++] = source[i];
        }
    }

    bool nobody_listens(const Node& n) const {
        if (n.outputs.empty()) return false;
        for (std::size_t buf : n.outputs)
            if (!buffers_[buf].readers.empty()) return false;
        return true;
    }

    void finish(Node& n) {
        // A finished block stops holding its inputs' data.
        for (std::size_t edge : n.input_edges) {
            if (edge == none) continue;
            auto& readers = input_buffer(edge).readers;
            readers.erase(std::remove(readers.begin(), readers.end(), edge), readers.end());
        }
        FinishContext ctx;
        n.planned->block->finish(ctx);
        n.done = true;
        for (std::size_t buf : n.outputs) buffers_[buf].ended = true;
        for (OutputFile* file : ContextAccess::published(ctx)) published_.push_back(file);
        auto& figures = ContextAccess::figures(ctx);
        auto& lines = ContextAccess::lines(ctx);
        if (!figures.empty() || !lines.empty())
            result_.reports.push_back(
                {n.planned->name, n.planned->spec().type, std::move(figures), std::move(lines)});
    }

    std::string stream_name(const PortBuffer& buf) const {
        const PlannedBlock& from = plan_.blocks[buf.block];
        return from.name + "." + from.output_ports[buf.port].name;
    }

    // Counts the `count` samples a block just wrote after buf's end; strict runs stop at the
    // first missing one.
    void track_missing(PortBuffer& buf, std::size_t count) {
        track_missing(buf, std::span<const double>(buf.data.data() + buf.size, count),
                      buf.timed ? std::span<const double>(buf.time.data() + buf.size, count)
                                : std::span<const double>(),
                      buf.end_position());
    }
    // The same for samples [first, first + data.size()) of buf's stream, wherever they are.
    void track_missing(PortBuffer& buf, std::span<const double> data, std::span<const double> time,
                       std::uint64_t first) {
        const std::uint64_t before = buf.gaps.missing();
        buf.gaps.scan(data, time, first);
        if (plan_.strict_missing && buf.gaps.missing() > before) {
            const StreamPoint at = buf.gaps.first_at();
            throw RunError("'" + stream_name(buf) + "' has a missing (NaN) sample at sample " +
                           std::to_string(at.index) + " (t = " + time_text(at.time_s) +
                           " s), and this run is strict about missing data (--strict or "
                           "graph.strict_missing)");
        }
    }

    // on_missing = "hold" and "fail", which the runtime applies to any block's inputs.
    std::span<const double> apply_input_policy(Node& n, std::size_t port,
                                               std::span<const double> data,
                                               std::span<const double> time, std::uint64_t first) {
        const MissingPolicy policy = n.planned->missing_policy;
        if (policy != MissingPolicy::hold && policy != MissingPolicy::fail) return data;
        std::size_t first_missing = data.size();
        for (std::size_t i = 0; i < data.size(); ++i)
            if (is_missing(data[i])) {
                first_missing = i;
                break;
            }
        if (first_missing == data.size()) return data;
        if (policy == MissingPolicy::fail) {
            const PlannedBlock& b = *n.planned;
            const PortBuffer& buf = input_buffer(n.input_edges[port]);
            const double t = buf.gaps.time_of(time, first_missing, first + first_missing);
            throw DataError("input '" + b.input_ports[port].name + "' (from '" + stream_name(buf) +
                            "'): sample " + std::to_string(first + first_missing) +
                            " (t = " + time_text(t) + " s) is missing, and on_missing = \"fail\"");
        }
        SampleVector& filled = n.held_scratch[port];
        if (filled.size() < data.size()) filled.resize(std::max(data.size(), 2 * chunk_));
        double last = n.held[port];
        for (std::size_t i = 0; i < data.size(); ++i) {
            if (!is_missing(data[i])) last = data[i];
            filled[i] = is_missing(data[i]) ? last : data[i];
        }
        return std::span<const double>(filled.data(), data.size());
    }

    // After a call: the last valid sample each held input consumed.
    void remember_held(Node& n) {
        for (std::size_t p = 0; p < n.held.size(); ++p) {
            if (n.input_edges[p] == none) continue;
            const std::size_t used = ContextAccess::consumed(n.ctx, p);
            const std::span<const double> in = ContextAccess::in_channel(n.ctx, p);
            if (used > 0 && !is_missing(in[used - 1])) n.held[p] = in[used - 1];
        }
    }

    // Every block input that met missing samples or time gaps: a line for the user and figures
    // for summaries, on the block's own report.
    // "gyro[x]" -> "gyro": a channel's port or block, as the graph file names it.
    void report_missing_data() {
        for (PortBuffer& buf : buffers_) buf.gaps.finish();
        // The channels of one stream share its timestamps: their time gaps are reported once per
        // reading block (all its instances) and stream.
        std::set<std::tuple<std::string, std::size_t, std::string>> time_gaps_reported;
        for (const Node& n : nodes_) {
            const PlannedBlock& b = *n.planned;
            for (std::size_t p = 0; p < n.input_edges.size(); ++p) {
                if (n.input_edges[p] == none) continue;
                const PortBuffer& buf = buffers_[edge_buffer_[n.input_edges[p]]];
                const GapTracker& g = buf.gaps;
                // Time gaps are the source's: blocks downstream carry the same timestamps, so
                // they are reported once, at the blocks that read a source.
                const bool from_source = plan_.blocks[buf.block].input_ports.empty();
                std::uint64_t time_gaps = from_source ? g.time_gaps() : 0;
                std::string port = b.input_ports[p].name, stream = stream_name(buf);
                if (time_gaps > 0) {
                    const std::string producer_port =
                        without_channel(plan_.blocks[buf.block].output_ports[buf.port].name);
                    const bool fresh = time_gaps_reported
                                           .emplace(without_channel(b.name), buf.block,
                                                    producer_port + "/" + without_channel(port))
                                           .second;
                    if (!fresh) time_gaps = 0;
                    if (fresh && g.missing() == 0) { // the whole stream's, not one channel's
                        port = without_channel(port);
                        stream = plan_.blocks[buf.block].name + "." + producer_port;
                    }
                }
                if (g.missing() == 0 && time_gaps == 0) continue;
                MissingDataReport r{b.name,
                                    b.spec().type,
                                    port,
                                    stream,
                                    missing_policy_name(b.missing_policy),
                                    missing_policy_text(b.spec(), b.missing_policy),
                                    g.missing(),
                                    g.gaps(),
                                    g.longest(),
                                    g.first_at(),
                                    g.longest_at(),
                                    time_gaps,
                                    g.longest_time_gap_s(),
                                    g.longest_time_gap_at(),
                                    g.listed()};
                BlockReport& report = report_of(b);
                for (Figure& f : r.figures()) report.figures.push_back(std::move(f));
                result_.missing.push_back(std::move(r));
            }
        }
    }

    BlockReport& report_of(const PlannedBlock& b) {
        for (BlockReport& r : result_.reports)
            if (r.block == b.name) return r;
        result_.reports.push_back({b.name, b.spec().type, {}, {}});
        return result_.reports.back();
    }

    // Nothing could move: a block that holds its output back (a zero-phase filter, any
    // whole-record block) waits for input that another branch of the same source cannot take,
    // because its reader waits for the held output. A full buffer moves to a spill file in the
    // scratch folder, its writer goes on, and its readers read it back in order: memory stays
    // bounded whatever the recording's length. The buffer chosen is the one whose readers are
    // furthest apart (one took it all, one waits), else the one nearest the join (the latest
    // writer in execution order). False when no buffer is full.
    bool spill_waiting_branch() {
        PortBuffer* chosen = nullptr;
        std::uint64_t chosen_spread = 0;
        for (PortBuffer& buf : buffers_) {
            if (nodes_[buf.block].done || buf.readers.empty() || buf.size == 0) continue;
            if (make_room(buf) >= chunk_) continue;
            std::uint64_t lo = buf.end_position(), hi = buf.base;
            for (std::size_t edge : buf.readers) {
                lo = std::min(lo, read_pos_[edge]);
                hi = std::max(hi, read_pos_[edge]);
            }
            const std::uint64_t spread = hi > lo ? hi - lo : 0;
            if (!chosen || spread > chosen_spread ||
                (spread == chosen_spread && buf.block >= chosen->block)) {
                chosen = &buf;
                chosen_spread = spread;
            }
        }
        if (!chosen) return false;
        PortBuffer& buf = *chosen;
        const std::size_t width = buf.timed ? 2 : 1;
        if (!buf.spill) {
            buf.spill = std::make_unique<estimation::SpillFile>(plan_.scratch_dir, width);
            buf.spill_first = buf.base;
        }
        SampleVector& records = spill_scratch_;
        records.resize(buf.size * width);
        for (std::size_t i = 0; i < buf.size; ++i) {
            records[i * width] = buf.data[i];
            if (buf.timed) records[i * width + 1] = buf.time[i];
        }
        buf.spill->append(buf.size, records.data());
        buf.spilled += buf.size;
        buf.base += buf.size;
        buf.size = 0;
        return true;
    }

    void report_spills() {
        for (const PortBuffer& buf : buffers_) {
            if (buf.spilled == 0) continue;
            std::string waiting;
            for (std::size_t edge : plan_.blocks[buf.block].output_edges[buf.port])
                waiting += (waiting.empty() ? "'" : ", '") +
                           plan_.blocks[plan_.edges[edge].to_block].name + "'";
            result_.notes.push_back("'" + stream_name(buf) + "': " + std::to_string(buf.spilled) +
                                    " samples waited in a scratch file for " + waiting +
                                    " (a block on another branch held its output back)");
        }
    }

    // A stop request in a live graph: every source ends here, the blocks downstream finish
    // with what they were given. Returns how many sources it finished.
    std::size_t end_sources() {
        result_.stopped = true;
        std::size_t ended = 0;
        for (Node& n : nodes_)
            if (!n.done && n.input_edges.empty()) {
                finish(n);
                ++ended;
            }
        return ended;
    }

    bool live_source_waiting() const {
        for (const Node& n : nodes_)
            if (!n.done && n.input_edges.empty() && n.planned->spec().live) return true;
        return false;
    }

    // Latency: the oldest arrival among the samples a block is about to be given.
    std::optional<LatencyTracker::Clock::time_point> oldest_arrival(const Node& n) const {
        std::optional<LatencyTracker::Clock::time_point> oldest;
        for (std::size_t edge : n.input_edges) {
            if (edge == none) continue;
            const auto a = latency_.arrival(edge_buffer_[edge], read_pos_[edge]);
            if (a && (!oldest || *a < *oldest)) oldest = a;
        }
        return oldest;
    }
    std::vector<std::uint64_t> output_positions(const Node& n) const {
        std::vector<std::uint64_t> at;
        for (std::size_t buf : n.outputs) at.push_back(buffers_[buf].end_position());
        return at;
    }
    // After a call: its latency, and its new outputs carry the arrival they came from.
    void record_latency(std::size_t b, std::optional<LatencyTracker::Clock::time_point> arrived,
                        const std::vector<std::uint64_t>& before) {
        if (!arrived) return;
        const Node& n = nodes_[b];
        latency_.record(b, *arrived, LatencyTracker::Clock::now());
        for (std::size_t p = 0; p < n.outputs.size(); ++p)
            if (buffers_[n.outputs[p]].end_position() > before[p])
                latency_.stamp(n.outputs[p], before[p], *arrived);
    }

    [[noreturn]] void stalled() {
        std::string waiting;
        for (const Node& n : nodes_)
            if (!n.done) waiting += (waiting.empty() ? "'" : ", '") + n.planned->name + "'";
        throw RunError("the graph stopped making progress; still waiting: " + waiting +
                       " (a block neither consumed nor produced data: plugin error)");
    }

    Plan& plan_;
    const ExecutionHooks& hooks_;
    LatencyTracker latency_;
    std::size_t chunk_ = default_chunk_size;
    std::vector<Node> nodes_;
    std::vector<ChainRun> chains_;
    std::vector<PortBuffer> buffers_;
    std::vector<std::uint64_t> read_pos_;
    std::vector<std::size_t> edge_buffer_; // buffer each edge reads
    std::vector<std::size_t> sources_;
    std::vector<std::size_t> given_scratch_;
    std::vector<EdgeCache> edge_cache_; // readers behind a spilled buffer
    SampleVector spill_scratch_;
    std::uint64_t total_ = 0;
    bool total_known_ = true;
    RunResult result_;
    std::vector<OutputFile*> published_;
};

} // namespace

RunResult execute(Plan& plan, const ExecutionHooks& hooks) {
    Executor executor(plan, hooks);
    return executor.run();
}

} // namespace sensorflow::runtime
