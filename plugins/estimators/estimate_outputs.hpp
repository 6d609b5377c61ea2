// What an estimator block can output, by name: the signal estimate, the noise estimate, a
// component's contribution, a state, each with its standard deviation; and the filter's
// diagnostics (innovation, its variance, NIS, log-likelihood). Names are resolved once, at start.
#pragma once

#include <sensorflow/estimation/model.hpp>
#include <sensorflow/value.hpp>

#include <string>
#include <vector>

namespace sensorflow::estimators {

struct OutputRequest {
    enum class Kind {
        signal,
        noise,
        measurement, ///< H x: signal plus modelled noise (without white measurement noise)
        component,   ///< one component's contribution H_c x_c
        state,
        innovation,
        innovation_variance,
        nis,
        log_likelihood
    };
    Kind kind = Kind::signal;
    bool std_dev = false;  ///< its standard deviation instead of its value
    std::size_t index = 0; ///< component or state index
};

inline const std::vector<std::string>& diagnostic_output_names() {
    static const std::vector<std::string> names = {
        "signal", "noise",         "measurement", "innovation", "innovation_variance",
        "nis",    "log_likelihood"};
    return names;
}

/// Reads one output name: "signal", "signal_std", "ramp", "ramp_std", "ramp.slope",
/// "ramp.slope_std", "innovation", ... A name the model does not know is a ConfigError at `where`.
inline OutputRequest parse_output(const std::string& name, const estimation::Model& model,
                                  const SourceLocation& where) {
    OutputRequest r;
    std::string base = name;
    if (base.size() > 4 && base.ends_with("_std")) {
        r.std_dev = true;
        base.resize(base.size() - 4);
    }
    using K = OutputRequest::Kind;
    const std::pair<const char*, K> fixed[] = {{"signal", K::signal},
                                               {"noise", K::noise},
                                               {"measurement", K::measurement},
                                               {"innovation", K::innovation},
                                               {"innovation_variance", K::innovation_variance},
                                               {"nis", K::nis},
                                               {"log_likelihood", K::log_likelihood}};
    for (const auto& [n, k] : fixed)
        if (base == n) {
            r.kind = k;
            if (r.std_dev && k != K::signal && k != K::noise && k != K::measurement)
                throw ConfigError("output '" + name + "' has no standard deviation", where);
            return r;
        }
    if (base.find('.') != std::string::npos) {
        r.kind = K::state;
        r.index = model.state_index(base, where);
        return r;
    }
    if (auto c = model.find_component(base)) {
        r.kind = K::component;
        r.index = *c;
        return r;
    }
    std::vector<std::string> known = diagnostic_output_names();
    for (std::size_t i = 0; i < model.component_count(); ++i)
        known.push_back(model.component(i).name());
    for (const auto& s : model.state_names()) known.push_back(s);
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    throw ConfigError("unknown output '" + name + "'", where,
                      "outputs are (each may end in _std): " + list);
}

} // namespace sensorflow::estimators
