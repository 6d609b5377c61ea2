#include "pseudo_model_block.hpp"
#include "estimator_blocks.hpp"

#include <sensorflow/estimation/model_toml.hpp>
#include <sensorflow/estimation/nearest_name.hpp>

#include <cmath>

namespace sensorflow::estimators {

namespace est = sensorflow::estimation;

namespace {

// The outputs every pseudo-model has, besides the offset model's components and states.
const std::vector<std::string>& fixed_outputs() {
    static const std::vector<std::string> names = {
        "signal",      "signal_std",      "offset",     "offset_std",
        "sensitivity", "sensitivity_std", "innovation", "innovation_variance",
        "nis",         "log_likelihood"};
    return names;
}

} // namespace

BlockSpec PseudoModelBlock::spec() {
    return BlockSpec("pseudo_model_ekf",
                     "The paper's pseudo-model EKF (section 4): corrects a sensor's offset and "
                     "sensitivity when no model of the signal exists.\n\n"
                     "State [sensitivity, offset states, signal]; measurement z = k a + b + v; the "
                     "signal's state equation a' = (z_prev - b) / k comes from the measurement, "
                     "and the correlation this creates between process and measurement noise is "
                     "modelled (docs/pseudo_model.md). Outputs: signal, offset, sensitivity (each "
                     "optionally _std), innovation, innovation_variance, nis, log_likelihood, an "
                     "offset component or a state (component.state), optionally _std.")
        .on_missing(MissingPolicy::skip,
                    "a missing measurement skips the update; the filter only predicts there "
                    "(the signal state holds its last estimate, the offset model "
                    "propagates), and the predicted-only samples are reported "
                    "(predicted_only_samples, longest_prediction_samples)")
        .input("in", "the sensor's measurement z")
        .outputs_named_by("outputs", "an estimate, by name")
        .param(ParamSpec::table("model",
                                "the offset's noise components (docs/models.md), e.g. as an "
                                "identification sink writes them; white components give R")
                   .require())
        .param(ParamSpec::strings("outputs", "estimates to output, e.g. [\"signal\", \"offset\"]")
                   .default_to(Value::Array{Value("signal")}))
        .param(ParamSpec::real("signal_variance_per_step",
                               "the signal's process noise per step: larger adapts faster to "
                               "changes, smaller attenuates more (unit^2)")
                   .at_least(0)
                   .default_to(0.0))
        .param(ParamSpec::real("signal_q",
                               "the signal's process noise as a density, times each time step "
                               "(unit^2/s); adds to signal_variance_per_step")
                   .in_unit("unit^2/s")
                   .at_least(0)
                   .default_to(0.0))
        .param(ParamSpec::real("measurement_variance",
                               "R, the white measurement noise (unit^2); default: the model's "
                               "white components. Sets the attenuation/adaptation trade-off")
                   .above(0))
        .param(ParamSpec::real("sensitivity", "initial sensitivity k (measurement per signal unit)")
                   .default_to(1.0))
        .param(ParamSpec::real("sensitivity_variance", "initial variance of k (0: known)")
                   .at_least(0)
                   .default_to(0.0))
        .param(ParamSpec::real("sensitivity_q", "random-walk density of k (1/s; 0: constant)")
                   .in_unit("1/s")
                   .at_least(0)
                   .default_to(0.0))
        .param(ParamSpec::real("signal_initial", "initial signal estimate").default_to(0.0))
        .param(ParamSpec::real("signal_initial_variance",
                               "its variance (default: the model's default_initial_variance)")
                   .at_least(0))
        .param(ParamSpec::real("adaptive_gate",
                               "beyond the paper: NIS above which a sample is taken as a change "
                               "of the signal and updated with adaptive_signal_variance (e.g. "
                               "10.83, chi-square 99.9%); 0: off")
                   .at_least(0)
                   .default_to(0.0))
        .param(ParamSpec::real("adaptive_signal_variance",
                               "the signal's process noise per step when the gate opens (unit^2)")
                   .at_least(0)
                   .default_to(0.0))
        .param(ParamSpec::boolean("reuse_converged_covariance",
                                  "with a known sensitivity, the covariance does not depend on the "
                                  "data: once it reaches its fixed point bit for bit it is kept "
                                  "instead of recomputed (identical results); false: recompute it "
                                  "at every sample, for comparisons")
                   .default_to(true))
        .param(ParamSpec::string("noise_correlation",
                                 "modelled (correct), or ignored (the naive filter, for "
                                 "comparison: it double-counts the measurement noise)")
                   .default_to("modelled")
                   .one_of({"modelled", "ignored"}));
}

PseudoModelBlock::Output PseudoModelBlock::parse_output(const std::string& name,
                                                        const SourceLocation& where) {
    Output o;
    const auto& fixed = fixed_outputs();
    for (std::size_t f = 0; f < fixed.size(); ++f)
        if (name == fixed[f]) {
            o.index = f;
            return o;
        }
    std::string base = name;
    if (base.size() > 4 && base.ends_with("_std")) {
        o.std_dev = true;
        base.resize(base.size() - 4);
    }
    if (base.find('.') != std::string::npos) {
        o.kind = Output::Kind::state;
        o.index = 1 + offset_.state_index(base, where); // after the sensitivity
        return o;
    }
    if (auto c = offset_.find_component(base)) {
        o.kind = Output::Kind::component;
        o.index = *c;
        return o;
    }
    std::vector<std::string> known = fixed;
    for (std::size_t i = 0; i < offset_.component_count(); ++i)
        known.push_back(offset_.component(i).name());
    for (const auto& s : offset_.state_names()) known.push_back(s);
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    const std::string hint = est::did_you_mean(name, known);
    throw ConfigError("unknown output '" + name + "'", where,
                      (hint.empty() ? "" : hint + "; ") + "outputs are: " + list +
                          " (components and states may end in _std)");
}

void PseudoModelBlock::start(StartContext& ctx) {
    const Parameters& p = ctx.params();
    name_ = ctx.instance_name();
    offset_ = est::model_from_value(p.value("model"));
    const StreamInfo& in = ctx.input(0);
    irregular_ = !in.is_uniform();
    options_.dt = 1.0 / in.sample_rate_hz;
    options_.t0 = in.start_time_s;
    options_.sensitivity = p.real("sensitivity");
    options_.sensitivity_variance = p.real("sensitivity_variance");
    options_.sensitivity_q = p.real("sensitivity_q");
    options_.signal_variance_per_step = p.real("signal_variance_per_step");
    options_.signal_q = p.real("signal_q");
    options_.signal_initial = p.real("signal_initial");
    if (p.has("signal_initial_variance"))
        options_.signal_initial_variance = p.real("signal_initial_variance");
    if (p.has("measurement_variance"))
        options_.measurement_variance = p.real("measurement_variance");
    options_.adaptive_gate = p.real("adaptive_gate");
    options_.adaptive_signal_variance = p.real("adaptive_signal_variance");
    options_.reuse_fixed_point = p.boolean("reuse_converged_covariance");
    options_.correlation = p.string("noise_correlation") == "ignored"
                               ? est::NoiseCorrelation::ignored
                               : est::NoiseCorrelation::modelled;
    if (options_.sensitivity == 0.0 || !std::isfinite(options_.sensitivity))
        p.fail("sensitivity", "the sensitivity must be a finite number other than 0",
               "the pseudo-model divides the measurement by it");
    // Checks the model and builds the filter even in a dry run, so validation reports the errors.
    filter_ = est::make_pseudo_model_filter(offset_, options_);
    n_ = filter_->state_size();

    const Value& names = p.value("outputs");
    for (const Value& v : names.as_array()) {
        Output o = parse_output(v.as_string(), v.where());
        need_state_ = need_state_ || o.kind != Output::Kind::fixed;
        log_likelihood_requested_ = log_likelihood_requested_ || v.as_string() == "log_likelihood";
        need_covariance_ = need_covariance_ || (o.kind != Output::Kind::fixed && o.std_dev);
        outputs_.push_back(o);
    }
    for (std::size_t o = 0; o < outputs_.size(); ++o) {
        StreamInfo& s = ctx.output(o);
        const std::string& name = names.as_array()[o].as_string();
        s.name = ctx.instance_name() + "." + name;
        s.unit = name == "nis" || name == "log_likelihood" || name.starts_with("sensitivity")
                     ? std::string()
                 : name == "innovation_variance" ? (in.unit.empty() ? "" : "(" + in.unit + ")^2")
                                                 : in.unit;
    }
    if (ctx.dry_run()) return;
    const std::size_t c = ctx.chunk_size() * 2;
    if (need_state_) state_.resize(c * n_);
    if (need_covariance_) covariance_.resize(c * n_ * n_);
    row_.resize(static_cast<Eigen::Index>(offset_.state_size()));
}

void PseudoModelBlock::process(ProcessContext& ctx) {
    const std::size_t count = ctx.in(0).size();
    est::PseudoModelOutputs out;
    if (need_state_) out.state = std::span(state_).first(count * n_);
    if (need_covariance_) out.covariance = std::span(covariance_).first(count * n_ * n_);
    // Fixed outputs are written by the filter straight into the output ports.
    std::span<double>* fixed_spans[] = {
        &out.signal,      &out.signal_std,      &out.offset,     &out.offset_std,
        &out.sensitivity, &out.sensitivity_std, &out.innovation, &out.innovation_variance,
        &out.nis,         &out.log_likelihood};
    for (std::size_t o = 0; o < outputs_.size(); ++o)
        if (outputs_[o].kind == Output::Kind::fixed)
            *fixed_spans[outputs_[o].index] = ctx.out(o).first(count);
    const std::span<const double> times = irregular_ ? ctx.in_time(0) : std::span<const double>();
    filter_->run(ctx.in(0), out, times);
    predictions_.add(ctx.in(0));
    if (!out.log_likelihood.empty())
        for (std::size_t k = 0; k < count; ++k) llf_sum_ += out.log_likelihood[k];

    const auto ni = static_cast<Eigen::Index>(n_);
    const auto no = static_cast<Eigen::Index>(offset_.state_size());
    const std::uint64_t first_index = ctx.in_position(0);
    for (std::size_t o = 0; o < outputs_.size(); ++o) {
        const Output& req = outputs_[o];
        if (req.kind == Output::Kind::fixed) continue;
        std::span<double> dst = ctx.out(o);
        for (std::size_t k = 0; k < count; ++k) {
            const Eigen::Map<const est::Vector> x(state_.data() + k * n_, ni);
            const double* pk = need_covariance_ ? covariance_.data() + k * n_ * n_ : nullptr;
            if (req.kind == Output::Kind::state) {
                const auto i = static_cast<Eigen::Index>(req.index);
                dst[k] = req.std_dev ? std::sqrt(std::max(0.0, pk[i * ni + i])) : x(i);
                continue;
            }
            const double t = irregular_
                                 ? times[k]
                                 : options_.t0 + static_cast<double>(first_index + k) * options_.dt;
            offset_.contribution_row(req.index, t, 0, row_);
            if (!req.std_dev) {
                dst[k] = row_.dot(x.segment(1, no));
            } else {
                const Eigen::Map<const est::Matrix> p(pk, ni, ni);
                dst[k] = std::sqrt(
                    std::max(0.0, (row_ * p.block(1, 1, no, no) * row_.transpose())(0, 0)));
            }
        }
    }
}

void PseudoModelBlock::finish(FinishContext& ctx) {
    predictions_.report(ctx, name_);
    const std::size_t observed = filter_->observed();
    if (observed == 0) return;
    ctx.report("mean_nis", filter_->nis_sum() / static_cast<double>(observed));
    if (log_likelihood_requested_) ctx.report("log_likelihood", llf_sum_);
    ctx.report("observed_samples", static_cast<double>(observed));
    ctx.report("final_sensitivity", filter_->state()(0));
    if (irregular_) ctx.report("discretizations", static_cast<double>(filter_->discretizations()));
    if (options_.adaptive_gate > 0.0)
        ctx.report("adaptations", static_cast<double>(filter_->adaptations()));
    if (const auto at = filter_->covariance_fixed_point())
        ctx.report("covariance_fixed_point_sample", static_cast<double>(*at));
}

std::vector<std::string> PseudoModelBlock::summary() const {
    std::string states;
    for (const auto& s : filter_->state_names()) states += (states.empty() ? "" : ", ") + s;
    return {
        std::to_string(n_) + " states (" + states +
            "), R = " + std::to_string(filter_->measurement_variance()) +
            (options_.correlation == est::NoiseCorrelation::modelled
                 ? ", noise correlation modelled"
                 : ", noise correlation ignored") +
            (irregular_ ? ", discretized per actual time step" : ""),
    };
}

BlockRegistration pseudo_model_registration() {
    return block<PseudoModelBlock>();
}

} // namespace sensorflow::estimators
