// `kalman`: the linear Kalman filter (or RTS smoother) over a model written as signal and noise
// components (the paper's section 3.2). On irregular streams the model is discretized for each
// actual time step (cached), and a NaN measurement means prediction only.
#pragma once

#include "estimate_outputs.hpp"
#include "prediction_count.hpp"

#include <sensorflow/estimation/kalman_filter.hpp>
#include <sensorflow/estimation/rts_smoother.hpp>
#include <sensorflow/sdk.hpp>

#include <cstdio>
#include <memory>

namespace sensorflow::estimators {

class KalmanBlock final : public Block {
public:
    static BlockSpec spec();
    ~KalmanBlock() override;
    void start(StartContext& ctx) override;
    void process(ProcessContext& ctx) override;
    void finish(FinishContext& ctx) override;
    std::vector<std::string> summary() const override;

private:
    void gather(const ProcessContext& ctx, std::size_t count);
    void track_time_steps(std::span<const double> times);
    void emit(ProcessContext& ctx, std::size_t count, std::size_t out_offset,
              std::uint64_t first_index, std::span<const double> times);
    bool wants(OutputRequest::Kind kind, bool std_dev) const;
    /// The signal and the filter's diagnostics: the filter writes them per sample itself.
    static bool computed_by_filter(OutputRequest::Kind kind);
    /// The filter's per-sample result that output `r` copies (values `stride` apart), or nullptr
    /// when the output is computed from the state.
    const double* filter_column(const OutputRequest& r, std::size_t& stride) const;

    estimation::Model model_;
    std::unique_ptr<estimation::Filter> filter_;
    std::unique_ptr<estimation::RtsSmoother> smoother_;
    std::vector<OutputRequest> outputs_;
    bool need_covariance_ = false, need_state_ = false, smoother_mode_ = false, irregular_ = false;
    double rate_ = 1.0, t0_ = 0.0;
    std::size_t n_ = 0, m_ = 0;
    // Per-chunk scratch, sized at start.
    std::vector<double> z_, x_, p_, innovation_, innovation_variance_, nis_, llf_, signal_,
        signal_std_, times_;
    estimation::Matrix h_, hs_;
    estimation::RowVector row_;
    // Smoother: timestamps of irregular input wait in a temporary file until the backward pass.
    std::FILE* time_spill_ = nullptr;
    std::uint64_t drained_ = 0;
    bool smoothed_ = false;
    PredictionCount predictions_;
    std::string per_step_components_; // names, on irregular streams
    double longest_step_ = 0.0, last_time_ = 0.0;
    bool have_time_ = false;
    std::string name_;
};

} // namespace sensorflow::estimators
