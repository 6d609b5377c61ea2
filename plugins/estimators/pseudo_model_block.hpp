// `pseudo_model_ekf`: the paper's pseudo-model (section 4) as a block. The sensor's offset is
// modelled (noise components, as identification sinks write them), its sensitivity is constant or
// a random walk, and the signal has no model: its one state is predicted from the previous
// measurement. Equations and the treatment of the noise correlation this creates:
// sensorflow/estimation/pseudo_model_ekf.hpp and docs/pseudo_model.md.
#pragma once

#include "prediction_count.hpp"

#include <sensorflow/estimation/pseudo_model_ekf.hpp>
#include <sensorflow/sdk.hpp>

#include <memory>

namespace sensorflow::estimators {

class PseudoModelBlock final : public Block {
public:
    static BlockSpec spec();
    void start(StartContext& ctx) override;
    void process(ProcessContext& ctx) override;
    void finish(FinishContext& ctx) override;
    std::vector<std::string> summary() const override;

private:
    struct Output {
        enum class Kind { fixed, component, state } kind = Kind::fixed;
        bool std_dev = false;
        std::size_t index = 0; ///< fixed output, component, or index into the full state
    };
    Output parse_output(const std::string& name, const SourceLocation& where);

    std::unique_ptr<estimation::PseudoModelFilter> filter_;
    estimation::Model offset_;
    estimation::PseudoModelOptions options_;
    std::vector<Output> outputs_;
    bool need_state_ = false, need_covariance_ = false, irregular_ = false,
         log_likelihood_requested_ = false;
    std::size_t n_ = 0;
    // Per-chunk results, sized at start.
    std::vector<double> state_, covariance_;
    estimation::RowVector row_;
    double llf_sum_ = 0.0;
    PredictionCount predictions_;
    std::string name_;
};

} // namespace sensorflow::estimators
