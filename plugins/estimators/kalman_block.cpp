#include "kalman_block.hpp"
#include "estimator_blocks.hpp"

#include <sensorflow/estimation/model_toml.hpp>

#include <algorithm>
#include <cmath>

namespace sensorflow::estimators {

namespace est = sensorflow::estimation;
using Kind = OutputRequest::Kind;

BlockSpec KalmanBlock::spec() {
    return BlockSpec(
               "kalman",
               "Linear Kalman filter or RTS smoother over a model of signal and noise "
               "components.\n\n"
               "The model is written as in docs/models.md; outputs are named: signal, noise, "
               "measurement, a component, a state (component.state), each optionally with _std, "
               "and innovation, innovation_variance, nis, log_likelihood.")
        .on_missing(MissingPolicy::skip,
                    "a missing measurement skips the update (per channel); the filter only "
                    "predicts there, so its outputs are the prediction with its growing "
                    "standard deviation, and the predicted-only samples are reported "
                    "(predicted_only_samples, longest_prediction_samples)")
        .inputs_named_by("inputs", "a measurement channel of the model, in order")
        .outputs_named_by("outputs", "an estimate, by name")
        .variable_production()
        .param(ParamSpec::table("model", "signal and noise components (docs/models.md)").require())
        .param(ParamSpec::strings("inputs", "input port per measurement channel")
                   .default_to(Value::Array{Value("in")}))
        .param(
            ParamSpec::strings(
                "outputs", "estimates to output, e.g. [\"signal\", \"signal_std\", \"ramp.slope\"]")
                .default_to(Value::Array{Value("signal")}))
        .param(
            ParamSpec::string(
                "mode", "causal filter, or smoother over the whole recording (emits after the end)")
                .default_to("filter")
                .one_of({"filter", "smoother"}));
}

KalmanBlock::~KalmanBlock() {
    if (time_spill_) std::fclose(time_spill_);
}

void KalmanBlock::start(StartContext& ctx) {
    const Parameters& p = ctx.params();
    name_ = ctx.instance_name();
    model_ = est::model_from_value(p.value("model"));
    m_ = model_.measurement_size();
    n_ = model_.state_size();
    if (ctx.input_count() != m_)
        p.fail("inputs",
               "the model has " + std::to_string(m_) + " measurement channel(s) but " +
                   std::to_string(ctx.input_count()) + " input(s) are named",
               "name one input per channel of the model");
    const StreamInfo& in = ctx.input(0);
    rate_ = in.sample_rate_hz;
    t0_ = in.start_time_s;
    irregular_ = !in.is_uniform();
    model_.validate(1.0 / rate_);
    smoother_mode_ = p.string("mode") == "smoother";
    // On timestamps, a component stated per step grows by one step across a time gap of any
    // length: said at the end of a run that met such a gap.
    if (irregular_)
        for (std::size_t i = 0; i < model_.component_count(); ++i) {
            const est::Component& c = model_.component(i);
            if (c.state_size() > 0 && !c.depends_on_dt() && c.type() != "random_constant")
                per_step_components_ += (per_step_components_.empty() ? "" : ", ") + c.name();
        }

    const Value& names = p.value("outputs");
    for (const Value& v : names.as_array()) {
        OutputRequest r = parse_output(v.as_string(), model_, v.where());
        if (smoother_mode_ && (r.kind == Kind::innovation || r.kind == Kind::innovation_variance ||
                               r.kind == Kind::nis || r.kind == Kind::log_likelihood))
            throw ConfigError("output '" + v.as_string() +
                                  "' is a filter diagnostic; the smoother has none",
                              v.where(), "use mode = \"filter\" for innovations");
        // The filter computes the signal and its diagnostics itself; every other output, and
        // every output of the smoother, is computed here from the state (and P for a _std).
        const bool from_state = smoother_mode_ || !computed_by_filter(r.kind);
        need_state_ = need_state_ || from_state;
        need_covariance_ = need_covariance_ || (from_state && r.std_dev);
        outputs_.push_back(r);
    }
    const std::string& unit = in.unit;
    for (std::size_t o = 0; o < outputs_.size(); ++o) {
        StreamInfo& s = ctx.output(o);
        s.name = ctx.instance_name() + "." + names.as_array()[o].as_string();
        const Kind k = outputs_[o].kind;
        s.unit = k == Kind::nis || k == Kind::log_likelihood ? ""
                 : k == Kind::innovation_variance ? (unit.empty() ? "" : "(" + unit + ")^2")
                 : k == Kind::state               ? std::string()
                                                  : unit;
        s.length = in.length;
    }

    est::FilterOptions options;
    options.dt = 1.0 / rate_;
    options.t0 = t0_;
    if (ctx.dry_run()) return;
    if (smoother_mode_) {
        est::SmootherOptions so;
        so.scratch_folder = ctx.scratch_dir();
        smoother_ = std::make_unique<est::RtsSmoother>(model_, options, so);
        if (irregular_) {
            time_spill_ = std::tmpfile();
            if (!time_spill_)
                throw Error("cannot create a temporary file for the smoother's timestamps");
        }
    } else {
        filter_ = est::make_filter(model_, options);
    }
    const std::size_t c = ctx.chunk_size() * 2;
    z_.resize(c * m_);
    x_.resize(c * n_);
    if (need_covariance_) p_.resize(c * n_ * n_);
    innovation_.resize(c * m_);
    innovation_variance_.resize(c * m_);
    nis_.resize(c);
    llf_.resize(c);
    signal_.resize(c * m_);
    signal_std_.resize(c * m_);
    times_.resize(c);
    h_.resize(static_cast<Eigen::Index>(m_), static_cast<Eigen::Index>(n_));
    hs_.resize(static_cast<Eigen::Index>(m_), static_cast<Eigen::Index>(n_));
    row_.resize(static_cast<Eigen::Index>(n_));
    model_.measurement_matrix(t0_, h_);
    model_.signal_matrix(t0_, hs_);
}

void KalmanBlock::track_time_steps(std::span<const double> times) {
    for (double t : times) {
        if (have_time_) longest_step_ = std::max(longest_step_, t - last_time_);
        last_time_ = t;
        have_time_ = true;
    }
}

void KalmanBlock::gather(const ProcessContext& ctx, std::size_t count) {
    if (!per_step_components_.empty()) track_time_steps(ctx.in_time(0).first(count));
    if (m_ == 1) { // one measurement: a copy, and one vectorized pass for the predictions
        const std::span<const double> z = ctx.in(0).first(count);
        std::copy(z.begin(), z.end(), z_.begin());
        predictions_.add(z);
        return;
    }
    for (std::size_t k = 0; k < count; ++k) {
        bool observed = false;
        for (std::size_t c = 0; c < m_; ++c) {
            const double z = ctx.in(c)[k];
            z_[k * m_ + c] = z;
            observed = observed || !is_missing(z);
        }
        predictions_.add(!observed);
    }
}

bool KalmanBlock::wants(Kind kind, bool std_dev) const {
    for (const OutputRequest& r : outputs_)
        if (r.kind == kind && r.std_dev == std_dev) return true;
    return false;
}

void KalmanBlock::process(ProcessContext& ctx) {
    const std::size_t count = ctx.in(0).size();
    if (!smoother_mode_) {
        gather(ctx, count);
        // Only what the outputs need: each per-sample result costs (the signal's standard
        // deviation a product with P, the log-likelihood a logarithm).
        est::FilterOutputs out;
        if (need_state_) out.state = std::span(x_).first(count * n_);
        if (need_covariance_) out.covariance = std::span(p_).first(count * n_ * n_);
        if (wants(Kind::innovation, false))
            out.innovation = std::span(innovation_).first(count * m_);
        if (wants(Kind::innovation_variance, false))
            out.innovation_variance = std::span(innovation_variance_).first(count * m_);
        if (wants(Kind::nis, false)) out.nis = std::span(nis_).first(count);
        if (wants(Kind::log_likelihood, false)) out.log_likelihood = std::span(llf_).first(count);
        if (wants(Kind::signal, false)) out.signal = std::span(signal_).first(count * m_);
        if (wants(Kind::signal, true)) out.signal_std = std::span(signal_std_).first(count * m_);
        filter_->run(std::span<const double>(z_).first(count * m_), out, ctx.in_time(0));
        emit(ctx, count, 0, ctx.in_position(0), ctx.in_time(0));
        for (std::size_t o = 0; o < outputs_.size(); ++o) {
            ctx.produce(o, count);
            if (irregular_) std::copy_n(ctx.in_time(0).data(), count, ctx.out_time(o).data());
        }
        return;
    }
    // Smoother: forward pass while the input lasts, then the outputs after it.
    if (count > 0) {
        gather(ctx, count);
        smoother_->push(std::span<const double>(z_).first(count * m_), ctx.in_time(0));
        if (time_spill_ &&
            std::fwrite(ctx.in_time(0).data(), sizeof(double), count, time_spill_) != count)
            throw Error("cannot write the smoother's timestamps to a temporary file");
    }
    if (!ctx.end_of_input()) return;
    if (!smoothed_) {
        smoother_->smooth();
        smoothed_ = true;
        if (time_spill_) std::rewind(time_spill_);
    }
    const std::size_t left = static_cast<std::size_t>(smoother_->samples() - drained_);
    std::size_t room = ctx.out(0).size();
    for (std::size_t o = 1; o < outputs_.size(); ++o) room = std::min(room, ctx.out(o).size());
    const std::size_t n = std::min({left, room, x_.size() / std::max<std::size_t>(n_, 1)});
    smoother_->read(drained_, std::span(x_).first(n * n_),
                    need_covariance_ ? std::span(p_).first(n * n_ * n_) : std::span<double>());
    std::span<const double> times;
    if (time_spill_) {
        if (std::fread(times_.data(), sizeof(double), n, time_spill_) != n)
            throw Error("cannot read the smoother's timestamps back");
        times = std::span<const double>(times_).first(n);
    }
    emit(ctx, n, 0, drained_, times);
    for (std::size_t o = 0; o < outputs_.size(); ++o) {
        ctx.produce(o, n);
        if (irregular_) std::copy_n(times_.data(), n, ctx.out_time(o).data());
    }
    drained_ += n;
    if (drained_ == smoother_->samples()) ctx.finish_stream();
}

bool KalmanBlock::computed_by_filter(Kind kind) {
    return kind == Kind::signal || kind == Kind::innovation || kind == Kind::innovation_variance ||
           kind == Kind::nis || kind == Kind::log_likelihood;
}

const double* KalmanBlock::filter_column(const OutputRequest& r, std::size_t& stride) const {
    stride = m_;
    if (smoother_mode_ || !computed_by_filter(r.kind)) return nullptr;
    switch (r.kind) {
    case Kind::signal:
        return r.std_dev ? signal_std_.data() : signal_.data();
    case Kind::innovation:
        return innovation_.data();
    case Kind::innovation_variance:
        return innovation_variance_.data();
    case Kind::nis:
        stride = 1;
        return nis_.data();
    case Kind::log_likelihood:
        stride = 1;
        return llf_.data();
    default:
        return nullptr;
    }
}

void KalmanBlock::emit(ProcessContext& ctx, std::size_t count, std::size_t out_offset,
                       std::uint64_t first_index, std::span<const double> times) {
    const auto ni = static_cast<Eigen::Index>(n_);
    const bool time_varying = model_.time_varying_output();
    for (std::size_t o = 0; o < outputs_.size(); ++o) {
        const OutputRequest& req = outputs_[o];
        double* dst = ctx.out(o).data() + out_offset;
        std::size_t stride = 1;
        if (const double* src = filter_column(req, stride)) {
            for (std::size_t k = 0; k < count; ++k) dst[k] = src[k * stride];
            continue;
        }
        for (std::size_t k = 0; k < count; ++k) {
            const double t =
                times.empty() ? t0_ + static_cast<double>(first_index + k) / rate_ : times[k];
            const Eigen::Map<const est::Vector> x(x_.data() + k * n_, ni);
            const bool have_p = need_covariance_;
            const Eigen::Map<const est::Matrix> p(have_p ? p_.data() + k * n_ * n_ : x_.data(),
                                                  have_p ? ni : 0, have_p ? ni : 0);
            auto value_of = [&](const est::RowVector& r, bool std_dev) {
                return std_dev ? std::sqrt(std::max(0.0, (r * p * r.transpose())(0, 0)))
                               : (r * x)(0, 0);
            };
            if (time_varying && req.kind != Kind::state) {
                model_.measurement_matrix(t, h_);
                model_.signal_matrix(t, hs_);
            }
            double v = 0.0;
            switch (req.kind) {
            case Kind::signal:
                row_ = hs_.row(0);
                v = value_of(row_, req.std_dev);
                break;
            case Kind::noise:
                row_ = h_.row(0) - hs_.row(0);
                v = value_of(row_, req.std_dev);
                break;
            case Kind::measurement:
                row_ = h_.row(0);
                v = value_of(row_, req.std_dev);
                break;
            case Kind::component:
                model_.contribution_row(req.index, t, 0, row_);
                v = value_of(row_, req.std_dev);
                break;
            case Kind::state:
                v = req.std_dev ? std::sqrt(std::max(0.0, p(static_cast<Eigen::Index>(req.index),
                                                            static_cast<Eigen::Index>(req.index))))
                                : x(static_cast<Eigen::Index>(req.index));
                break;
            default: // the filter's own results, served by filter_column()
                break;
            }
            dst[k] = v;
        }
    }
}

void KalmanBlock::finish(FinishContext& ctx) {
    predictions_.report(ctx, name_);
    if (!per_step_components_.empty() && longest_step_ > 2.0 / rate_) {
        ctx.report("longest_time_step_s", longest_step_, "s");
        ctx.print(name_ + ": the longest time step is " + detail::format_real(longest_step_) +
                  " s, but " + per_step_components_ +
                  " are stated per step: across it their uncertainty grew by one step only "
                  "(state them per second, with q or tau_s, for a filter that follows time)");
    }
    if (!filter_) return;
    const est::FilterTotals totals = filter_->totals();
    if (totals.observed_samples == 0) return;
    ctx.report("mean_nis", totals.nis_sum / static_cast<double>(totals.observed_samples));
    ctx.report("log_likelihood", totals.log_likelihood);
    ctx.report("observed_samples", static_cast<double>(totals.observed_samples));
    ctx.report("discretizations", static_cast<double>(filter_->discretizations()));
}

std::vector<std::string> KalmanBlock::summary() const {
    std::vector<std::string> lines{std::to_string(n_) + " states, " + std::to_string(m_) +
                                   " measurement channel(s), " +
                                   (smoother_mode_ ? "RTS smoother" : "filter") +
                                   (irregular_ ? ", discretized per actual time step" : "")};
    std::string states;
    for (const auto& s : model_.state_names()) states += (states.empty() ? "" : ", ") + s;
    lines.push_back("states: " + states);
    return lines;
}

BlockRegistration kalman_registration() {
    return block<KalmanBlock>();
}

} // namespace sensorflow::estimators
