#include "sensorflow/dsp/zero_phase_filter.hpp"

#include "sensorflow/dsp/filter_design_error.hpp"
#include "spill_file.hpp"

#include <sensorflow/missing.hpp>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace sensorflow::dsp {
namespace {

void check_length(std::size_t length, std::size_t padlen) {
    if (length <= padlen)
        throw FilterDesignError("padlen", "zero-phase filtering needs more samples than padlen = " +
                                              std::to_string(padlen) + ", got " +
                                              std::to_string(length));
}

} // namespace

std::size_t default_filtfilt_padlen(const Sos& sos) {
    const auto zero_b2 =
        std::count_if(sos.begin(), sos.end(), [](const SosSection& s) { return s[2] == 0.0; });
    const auto zero_a2 =
        std::count_if(sos.begin(), sos.end(), [](const SosSection& s) { return s[5] == 0.0; });
    // scipy counts first-order sections out so that odd orders get filtfilt's padding.
    const std::size_t taps =
        2 * sos.size() + 1 - static_cast<std::size_t>(std::min(zero_b2, zero_a2));
    return 3 * taps;
}

std::vector<double> filtfilt(const Sos& sos, std::span<const double> x,
                             std::optional<std::size_t> padlen) {
    SosFilter filter(sos);
    const std::size_t edge = padlen.value_or(default_filtfilt_padlen(sos));
    const std::size_t n = x.size();
    check_length(n, edge);
    // Odd extension: a point reflection of the signal about each end sample.
    std::vector<double> ext(n + 2 * edge);
    for (std::size_t i = 0; i < edge; ++i) {
        ext[i] = 2.0 * x[0] - x[edge - i];
        ext[edge + n + i] = 2.0 * x[n - 1] - x[n - 2 - i];
    }
    std::copy(x.begin(), x.end(), ext.begin() + static_cast<std::ptrdiff_t>(edge));

    filter.reset_steady_state(ext.front());
    filter.process(ext, ext);
    std::reverse(ext.begin(), ext.end());
    filter.reset_steady_state(ext.front());
    filter.process(ext, ext);
    std::reverse(ext.begin(), ext.end());
    return {ext.begin() + static_cast<std::ptrdiff_t>(edge),
            ext.begin() + static_cast<std::ptrdiff_t>(edge + n)};
}

ZeroPhaseFilter::ZeroPhaseFilter(Sos sos, const std::filesystem::path& spill_folder,
                                 ZeroPhaseOptions options)
    : filter_(std::move(sos))
    , padlen_(options.padlen.value_or(default_filtfilt_padlen(filter_.sos())))
    , block_samples_(options.block_samples) {
    if (block_samples_ == 0)
        throw FilterDesignError("block_samples", "block_samples must be at least 1");
    spill_ = std::make_unique<SpillFile>(spill_folder);
    head_.reserve(padlen_ + 1);
    tail_.assign(padlen_ + 1, 0.0);
    block_.resize(block_samples_);
}

ZeroPhaseFilter::~ZeroPhaseFilter() = default;
ZeroPhaseFilter::ZeroPhaseFilter(ZeroPhaseFilter&&) noexcept = default;
ZeroPhaseFilter& ZeroPhaseFilter::operator=(ZeroPhaseFilter&&) noexcept = default;

void ZeroPhaseFilter::push(std::span<const double> in) {
    if (finished_) throw std::logic_error("ZeroPhaseFilter::push after finish()");
    for (double x : in) {
        tail_[tail_next_] = x;
        tail_next_ = tail_next_ + 1 == tail_.size() ? 0 : tail_next_ + 1;
    }
    pushed_ += in.size();
    if (!forward_started_) {
        const std::size_t wanted = padlen_ + 1 - head_.size();
        const std::size_t taken = std::min(wanted, in.size());
        head_.insert(head_.end(), in.begin(), in.begin() + static_cast<std::ptrdiff_t>(taken));
        in = in.subspan(taken);
        if (head_.size() < padlen_ + 1) return;
        start_forward_pass();
    }
    forward(in);
}

void ZeroPhaseFilter::start_forward_pass() {
    const double x0 = head_[0];
    filter_.reset_steady_state(padlen_ > 0 ? 2.0 * x0 - head_[padlen_] : x0);
    // The start extension 2 x[0] - x[padlen], ..., 2 x[0] - x[1] only sets up the state: its
    // backward outputs are cut off, so its forward outputs are not kept.
    std::size_t done = 0;
    while (done < padlen_) {
        const std::size_t n = std::min(block_samples_, padlen_ - done);
        for (std::size_t i = 0; i < n; ++i) block_[i] = 2.0 * x0 - head_[padlen_ - done - i];
        filter_restarting(std::span(block_).first(n), std::span(block_).first(n),
                          forward_after_missing_);
        done += n;
    }
    forward_started_ = true;
    forward(head_);
    head_.clear();
}

void ZeroPhaseFilter::forward(std::span<const double> in) {
    while (!in.empty()) {
        const std::size_t n = std::min(block_samples_, in.size());
        const std::span<double> block = std::span(block_).first(n);
        filter_restarting(in.first(n), block, forward_after_missing_);
        spill_->write(spilled_, block);
        spilled_ += n;
        last_forward_output_ = block[n - 1];
        in = in.subspan(n);
    }
}

void ZeroPhaseFilter::finish() {
    if (finished_) throw std::logic_error("ZeroPhaseFilter::finish called twice");
    check_length(pushed_, padlen_);
    // End extension 2 x[n-1] - x[n-2], ..., 2 x[n-1] - x[n-1-padlen] from the ring of the last
    // padlen + 1 inputs; its forward outputs start the backward pass.
    const std::size_t ring = tail_.size();
    const auto last = [&](std::size_t back) { // x[n - 1 - back]
        return tail_[(tail_next_ + ring - 1 - back) % ring];
    };
    std::vector<double>& end_outputs = head_; // head_ is free once the forward pass started
    end_outputs.resize(padlen_);
    for (std::size_t i = 0; i < padlen_; ++i) end_outputs[i] = 2.0 * last(0) - last(i + 1);
    filter_restarting(end_outputs, end_outputs, forward_after_missing_);
    const double y_last = padlen_ > 0 ? end_outputs.back() : last_forward_output_;

    filter_.reset_steady_state(y_last);
    bool backward_after_missing = is_missing(y_last);
    std::reverse(end_outputs.begin(), end_outputs.end());
    filter_restarting(end_outputs, end_outputs, backward_after_missing);
    backward_pass(backward_after_missing);
    finished_ = true;
}

void ZeroPhaseFilter::filter_restarting(std::span<const double> in, std::span<double> out,
                                        bool& after_missing) {
    split_at_restarts(in, after_missing, [&](std::size_t begin, std::size_t end, bool restart) {
        if (restart) filter_.reset_steady_state(in[begin]);
        filter_.process(in.subspan(begin, end - begin), out.subspan(begin, end - begin));
    });
}

void ZeroPhaseFilter::backward_pass(bool after_missing) {
    // From the end of the file to its start; each block is replaced by the final output, which
    // drain() then reads forward.
    std::size_t stop = spilled_;
    while (stop > 0) {
        const std::size_t start = stop > block_samples_ ? stop - block_samples_ : 0;
        const std::span<double> block = std::span(block_).first(stop - start);
        spill_->read(start, block);
        std::reverse(block.begin(), block.end());
        filter_restarting(block, block, after_missing);
        std::reverse(block.begin(), block.end());
        spill_->write(start, block);
        stop = start;
    }
}

std::size_t ZeroPhaseFilter::drain(std::span<double> out) {
    if (!finished_) throw std::logic_error("ZeroPhaseFilter::drain before finish()");
    const std::size_t n = std::min(out.size(), pushed_ - drained_);
    spill_->read(drained_, out.first(n));
    drained_ += n;
    return n;
}

} // namespace sensorflow::dsp
