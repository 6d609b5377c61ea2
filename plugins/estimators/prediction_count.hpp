// How often an estimator only predicted (no measurement at a sample): the estimators' side of
// the missing-data contract, so that a filter that coasted through a gap says so.
#pragma once

#include <sensorflow/sdk.hpp>

#include <algorithm>
#include <cstdint>
#include <span>
#include <string>

namespace sensorflow::estimators {

class PredictionCount {
public:
    void add(bool predicted_only) {
        if (!predicted_only) {
            run_ = 0;
            return;
        }
        ++predicted_;
        longest_ = std::max(longest_, ++run_);
    }
    /// One chunk of measurements: a missing one is a sample the filter only predicted.
    void add(std::span<const double> measurements) {
        if (!any_missing(measurements)) { // the common case, one vectorized pass
            if (!measurements.empty()) run_ = 0;
            return;
        }
        for (double z : measurements) add(is_missing(z));
    }
    std::uint64_t predicted() const { return predicted_; }

    /// Figures predicted_only_samples and longest_prediction_samples, and a printed line when
    /// the filter predicted at all.
    void report(FinishContext& ctx, const std::string& block) const {
        ctx.report("predicted_only_samples", static_cast<double>(predicted_));
        ctx.report("longest_prediction_samples", static_cast<double>(longest_));
        if (predicted_ > 0)
            ctx.print(block + ": no measurement at " + std::to_string(predicted_) +
                      " samples (longest run " + std::to_string(longest_) +
                      "); the estimate there is the filter's prediction");
    }

private:
    std::uint64_t predicted_ = 0, longest_ = 0, run_ = 0;
};

} // namespace sensorflow::estimators
