// The runtime's side of the SDK contexts: the only code that writes their private fields.
#pragma once

#include <sensorflow/block.hpp>

namespace sensorflow::runtime {

class ContextAccess {
public:
    struct StartSetup {
        const Parameters* params;
        std::string instance_name;
        std::vector<std::vector<StreamInfo>> inputs; // per port, per channel
        std::vector<bool> connected;
        std::vector<std::vector<StreamInfo>> outputs;
        std::size_t chunk_size;
        bool dry_run;
        bool live;
        std::function<bool()> stop_check;
        std::filesystem::path scratch_dir;
        std::string provenance;
    };
    static void setup(StartContext& ctx, StartSetup s) {
        ctx.params_ = s.params;
        ctx.instance_name_ = std::move(s.instance_name);
        ctx.inputs_ = std::move(s.inputs);
        ctx.connected_ = std::move(s.connected);
        ctx.outputs_ = std::move(s.outputs);
        ctx.chunk_size_ = s.chunk_size;
        ctx.dry_run_ = s.dry_run;
        ctx.live_ = s.live;
        ctx.stop_check_ = std::move(s.stop_check);
        ctx.scratch_dir_ = std::move(s.scratch_dir);
        ctx.provenance_ = std::move(s.provenance);
    }
    static RateChange rate_change(const StartContext& ctx) { return ctx.rate_change_; }
    static std::vector<std::vector<StreamInfo>>& outputs(StartContext& ctx) { return ctx.outputs_; }
    static const std::vector<ConfigError>& problems(const StartContext& ctx) {
        return ctx.problems_;
    }

    /// Ports to channels: first[port] is a port's first channel, first.back() the channel count
    /// (the executor's input and output indices are channels).
    static void size(ProcessContext& ctx, std::vector<std::size_t> in_first,
                     std::vector<std::size_t> out_first) {
        const std::size_t inputs = in_first.back(), outputs = out_first.back();
        ctx.in_first_ = std::move(in_first);
        ctx.out_first_ = std::move(out_first);
        ctx.in_.assign(inputs, {});
        ctx.in_time_.assign(inputs, {});
        ctx.in_position_.assign(inputs, 0);
        ctx.consumed_.assign(inputs, 0);
        ctx.in_ended_.assign(inputs, false);
        ctx.out_.assign(outputs, {});
        ctx.out_time_.assign(outputs, {});
        ctx.out_position_.assign(outputs, 0);
        ctx.produced_.assign(outputs, 0);
        ctx.no_missing_.assign(outputs, false);
    }
    static void set_input(ProcessContext& ctx, std::size_t port, std::span<const double> data,
                          std::span<const double> time, std::uint64_t position, bool ended) {
        ctx.in_[port] = data;
        ctx.in_time_[port] = time;
        ctx.in_position_[port] = position;
        ctx.consumed_[port] = data.size();
        ctx.in_ended_[port] = ended;
    }
    static void set_output(ProcessContext& ctx, std::size_t port, std::span<double> data,
                           std::span<double> time, std::uint64_t position,
                           std::size_t default_produced) {
        ctx.out_[port] = data;
        ctx.out_time_[port] = time;
        ctx.out_position_[port] = position;
        ctx.produced_[port] = default_produced;
        ctx.no_missing_[port] = false;
    }
    static std::span<const double> in_channel(const ProcessContext& ctx, std::size_t channel) {
        return ctx.in_[channel];
    }
    static std::span<const double> in_channel_time(const ProcessContext& ctx, std::size_t channel) {
        return ctx.in_time_[channel];
    }
    static std::span<double> out_channel_time(const ProcessContext& ctx, std::size_t channel) {
        return ctx.out_time_[channel];
    }
    static void set_end_of_input(ProcessContext& ctx, bool end) { ctx.end_of_input_ = end; }
    static void clear_finished(ProcessContext& ctx) { ctx.stream_finished_ = false; }
    static bool stream_finished(const ProcessContext& ctx) { return ctx.stream_finished_; }
    static std::size_t produced(const ProcessContext& ctx, std::size_t port) {
        return ctx.produced_[port];
    }
    static bool no_missing(const ProcessContext& ctx, std::size_t channel) {
        return ctx.no_missing_[channel];
    }
    static std::size_t consumed(const ProcessContext& ctx, std::size_t port) {
        return ctx.consumed_[port];
    }

    static std::vector<Figure>& figures(FinishContext& ctx) { return ctx.figures_; }
    static std::vector<std::string>& lines(FinishContext& ctx) { return ctx.lines_; }
    static std::vector<OutputFile*>& published(FinishContext& ctx) { return ctx.published_; }
};

} // namespace sensorflow::runtime
