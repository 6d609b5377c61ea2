// `model_fit`: maximum-likelihood estimation of the free parameters of any model in the
// docs/models.md syntax (what statsmodels' UnobservedComponents.fit does), on a recording.
//
// The objective is the exact Gaussian log-likelihood the `kalman` block computes (prediction-
// error decomposition, statsmodels' llf_obs summed), for the stream's sample period. The free
// parameters, listed as `component.key` (`rrw.q`, `bias.tau_s`, `offset.ar[0]`), start from the
// values written in the model, so the usual start on a long recording is the allan sink's model
// file included into the graph (its fit is cheap and close); the others stay fixed. BFGS works on
// log(value) for positive parameters, so a variance can neither turn negative nor stall at 0;
// standard errors come from the numerical Hessian of log L at the maximum (delta method to the
// parameter itself), with AIC and BIC (k = the free parameters). A parameter driven towards 0
// (more than 30 e-folds below its start) is reported as at its bound: the data do not support
// that component.
//
// Memory: the samples are spilled to the run's scratch folder; a record of up to 2^23 samples
// (64 MiB) is read back once and held, a longer one is streamed back in chunks of 65536 for
// every likelihood evaluation, so a recording of any length needs at most that; time: one filter
// pass per evaluation, about 10 per BFGS iteration and 2 k^2 for the Hessian. `max_fit_samples`
// bounds it (the first ones).
#pragma once

#include "model_fragment.hpp"
#include "model_parameters.hpp"
#include "sample_spill.hpp"

#include <sensorflow/estimation/kalman_filter.hpp>
#include <sensorflow/estimation/model_toml.hpp>
#include <sensorflow/identification/quasi_newton.hpp>
#include <sensorflow/sdk.hpp>
#include <sensorflow/toml_value.hpp>

#include <Eigen/Dense>
#include <toml++/toml.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace sensorflow::identification {

class ModelFitSink final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec(
                   "model_fit",
                   "Maximum-likelihood fit of the free parameters of a model (docs/models.md "
                   "syntax) to a recording: the exact Kalman log-likelihood, BFGS on log "
                   "parameters from the values in the model, standard errors from the numerical "
                   "Hessian, AIC and BIC; writes the fitted model as a parameter file for the "
                   "estimator blocks. Samples spill to the scratch folder (bounded memory).")
            .on_missing(MissingPolicy::skip,
                        "a missing sample is not observed: the filter predicts through it, as "
                        "the kalman block does, and the likelihood counts the observed ones")
            .input("in", "the recording (e.g. a gyro at rest), uniformly sampled")
            .uniform_rate_only()
            .param(ParamSpec::table("model", "the model, with start values for the free "
                                             "parameters (docs/models.md)"))
            .param(ParamSpec::input_file("start_file",
                                         "instead of model: a parameter file holding it (the "
                                         "allan sink's model file, say), [blocks.B.model]"))
            .param(ParamSpec::string("start_block", "the block in start_file (default: its only "
                                                    "one)"))
            .param(ParamSpec::strings("free", "the parameters to estimate, as component.key or "
                                              "component.key[i], or [\"all\"]: every variance, "
                                              "sigma, density and time constant of the noise "
                                              "components; the others stay fixed")
                       .require())
            .param(ParamSpec::boolean("keep_start_if_worse",
                                      "write the start model, with the reason, when the fit "
                                      "does not converge or does not improve on it (instead of "
                                      "failing)")
                       .default_to(false))
            .param(ParamSpec::output_file("path", "parameter file to write the fitted model to "
                                                  "(needs target_block)"))
            .param(ParamSpec::string("target_block", "block instance the model file configures"))
            .param(ParamSpec::string("target_param", "parameter of that block holding the model")
                       .default_to("model"))
            .param(ParamSpec::integer("max_fit_samples",
                                      "the first samples used (0: all); each likelihood "
                                      "evaluation is one filter pass over them")
                       .default_to(0)
                       .at_least(0))
            .param(ParamSpec::integer("max_iterations", "BFGS iterations at most")
                       .default_to(200)
                       .at_least(1));
    }

    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        check_target(p, "target_block", "target_param");
        dt_ = 1.0 / ctx.input(0).sample_rate_hz;
        unit_ = ctx.input(0).unit;
        name_ = ctx.instance_name();
        provenance_ = ctx.provenance();
        if (p.has("model") == p.has("start_file"))
            throw ConfigError("model_fit needs exactly one of model and start_file",
                              p.block_location(),
                              "write the model here, or name the file that holds it");
        model_ = p.has("model") ? p.value("model")
                                : start_model(p.string("start_file"),
                                              p.has("start_block") ? p.string("start_block") : "",
                                              p.where("start_file"));
        keep_start_ = p.boolean("keep_start_if_worse");
        const estimation::Model parsed = estimation::model_from_value(model_);
        if (parsed.measurement_size() != 1)
            throw ConfigError("model_fit takes one channel, the model has " +
                                  std::to_string(parsed.measurement_size()),
                              p.where("model"));
        parsed.validate(dt_);
        std::vector<std::pair<std::string, SourceLocation>> addresses;
        for (const Value& v : p.value("free").as_array()) {
            if (v.as_string() != "all") {
                addresses.emplace_back(v.as_string(), v.where());
                continue;
            }
            for (const std::string& a : positive_parameters(model_))
                addresses.emplace_back(a, v.where());
        }
        for (const auto& [address, where] : addresses) {
            free_.push_back(free_parameter(model_, address, where));
            for (std::size_t i = 0; i + 1 < free_.size(); ++i)
                if (free_[i].address == free_.back().address)
                    throw ConfigError("'" + free_.back().address + "' is listed twice", where);
        }
        if (free_.empty())
            p.fail("free", "no free parameter", "list at least one, e.g. [\"white.variance\"]");
        max_samples_ = static_cast<std::uint64_t>(p.integer("max_fit_samples"));
        options_.max_iterations = static_cast<int>(p.integer("max_iterations"));
        // The objective is log L per sample and the optimiser's default tolerance (1e-7 on its
        // gradient) is kept: on a million samples it stops within ~0.1 log-likelihood units per
        // parameter, a few percent of a standard error; tighter, a parameter the data do not
        // determine keeps BFGS wandering along its flat direction for every iteration allowed.
        target_param_ = p.string("target_param");
        open_model_output(p, "path", file_, target_block_);
        if (!ctx.dry_run()) spill_.open(ctx.scratch_dir());
    }

    void process(ProcessContext& ctx) override {
        for (double v : ctx.in(0)) {
            if (!is_missing(v) && !std::isfinite(v))
                throw DataError("model_fit: an infinite sample; nothing written");
            spill_.push(v);
        }
    }

    void finish(FinishContext& ctx) override;

private:
    // The model table of [blocks.<block>.model] in a parameter file, with its file positions.
    static Value start_model(const std::string& file, const std::string& block,
                             const SourceLocation& named_at) {
        toml::table doc;
        try {
            doc = toml::parse_file(file);
        } catch (const toml::parse_error& e) {
            throw ConfigError(std::string(e.description()), location_of(e.source(), file));
        } catch (const std::exception& e) {
            throw ConfigError("cannot read '" + file + "': " + e.what(), named_at);
        }
        const toml::table* blocks = doc["blocks"].as_table();
        if (!blocks || blocks->empty() || (block.empty() && blocks->size() != 1))
            throw ConfigError("'" + file + "' must hold one [blocks.NAME.model] table", named_at,
                              "say which block with start_block");
        const std::string name = block.empty() ? std::string(blocks->begin()->first.str()) : block;
        const toml::node* b = blocks->get(name);
        const toml::node* model = b && b->is_table() ? b->as_table()->get("model") : nullptr;
        if (!model || !model->is_table())
            throw ConfigError("'" + file + "' has no [blocks." + name + ".model] table", named_at);
        return to_value(*model, file);
    }
    Value model_at(const Eigen::VectorXd& u) const {
        Value m = model_;
        for (std::size_t i = 0; i < free_.size(); ++i)
            m = with_parameter(m, free_[i],
                               free_[i].from_unconstrained(u(static_cast<Eigen::Index>(i))));
        return m;
    }
    // log L and the observed samples; -inf where the model is not admissible.
    std::pair<double, std::size_t> log_likelihood(const Value& model);
    std::uint64_t fit_samples() const {
        return max_samples_ ? std::min<std::uint64_t>(max_samples_, spill_.size()) : spill_.size();
    }
    // Records up to this many samples (64 MiB) are read back once and kept for every
    // evaluation; longer ones are streamed from the spill file each time (bounded memory).
    static constexpr std::uint64_t in_memory_limit = std::uint64_t{1} << 23;

    double dt_ = 1.0;
    std::string unit_, name_, provenance_, target_block_, target_param_;
    Value model_;
    std::vector<FreeParameter> free_;
    std::uint64_t max_samples_ = 0;
    bool keep_start_ = false;
    MinimizeOptions options_;
    SampleSpill spill_;
    std::vector<double> held_;
    std::optional<OutputFile> file_;
};

inline std::pair<double, std::size_t> ModelFitSink::log_likelihood(const Value& model) {
    try {
        const estimation::Model m = estimation::model_from_value(model);
        auto filter = estimation::make_filter(m, {.dt = dt_});
        const std::uint64_t total = fit_samples();
        if (total <= in_memory_limit) {
            if (held_.size() != total) held_ = spill_.read(total, 0); // once, the first time
            filter->run(held_);
        } else {
            for (std::uint64_t first = 0; first < total;) {
                const std::uint64_t n = std::min<std::uint64_t>(65536, total - first);
                filter->run(spill_.read(n, first));
                first += n;
            }
        }
        const estimation::FilterTotals t = filter->totals();
        if (!std::isfinite(t.log_likelihood))
            return {-std::numeric_limits<double>::infinity(), t.observed_samples};
        return {t.log_likelihood, t.observed_samples};
    } catch (const ConfigError&) { // a trial outside the admissible region (non-stationary...)
        return {-std::numeric_limits<double>::infinity(), 0};
    }
}

inline void ModelFitSink::finish(FinishContext& ctx) {
    const std::string who = "model_fit '" + name_ + "'";
    const auto k = static_cast<Eigen::Index>(free_.size());
    Eigen::VectorXd u0(k);
    for (Eigen::Index i = 0; i < k; ++i)
        u0(i) = free_[static_cast<std::size_t>(i)].to_unconstrained(
            free_[static_cast<std::size_t>(i)].start);
    const auto [start_llf, observed] = log_likelihood(model_);
    if (observed < 10 * free_.size())
        throw DataError(who + ": " + std::to_string(observed) + " observed samples for " +
                        std::to_string(free_.size()) +
                        " free parameters (10 per parameter needed); nothing written");
    if (!std::isfinite(start_llf))
        throw DataError(who + ": the likelihood is not finite at the start values; nothing "
                              "written");
    const double scale = static_cast<double>(observed);
    // Ctrl-C during the fit: the CLI's watchdog ends the run (no output is renamed into place).
    auto objective = [&](const Eigen::VectorXd& u) {
        return -log_likelihood(model_at(u)).first / scale;
    };
    const MinimizeResult r = minimize_bfgs(objective, u0, options_);
    if (!r.converged && !keep_start_)
        throw ProcessingError(who + ": the likelihood's maximum was not reached in " +
                              std::to_string(r.iterations) + " iterations (log L per sample " +
                              real_text(-r.value) +
                              "); raise max_iterations or start closer; nothing written");
    const double llf = -r.value * scale;
    const Eigen::MatrixXd h = numerical_hessian(objective, r.x, Eigen::VectorXd::Ones(k)) * scale;
    std::vector<double> se(free_.size(), std::numeric_limits<double>::quiet_NaN());
    std::string se_problem;
    const Eigen::LLT<Eigen::MatrixXd> llt(h);
    if (!h.allFinite() || llt.info() != Eigen::Success) {
        se_problem = "the information matrix is not positive definite (a parameter the data do "
                     "not determine)";
    } else {
        const Eigen::MatrixXd cov = llt.solve(Eigen::MatrixXd::Identity(k, k));
        for (Eigen::Index i = 0; i < k; ++i) {
            const FreeParameter& f = free_[static_cast<std::size_t>(i)];
            const double v = f.from_unconstrained(r.x(i));
            se[static_cast<std::size_t>(i)] =
                std::sqrt(cov(i, i)) * (f.positive ? v : 1.0); // delta method for exp(u)
        }
    }
    const double n = static_cast<double>(observed);
    const double aic = -2.0 * llf + 2.0 * static_cast<double>(k);
    const double bic = -2.0 * llf + static_cast<double>(k) * std::log(n);
    ctx.report("log_likelihood", llf);
    ctx.report("start_log_likelihood", start_llf);
    ctx.report("aic", aic);
    ctx.report("bic", bic);
    ctx.report("iterations", r.iterations);
    ctx.report("samples", n);
    std::vector<std::string> comments = {
        "written by sensorflow model_fit '" + name_ + "': exact Gaussian maximum likelihood (" +
        std::to_string(observed) + " observed samples, dt = " + real_text(dt_) + " s)"};
    for (Eigen::Index i = 0; i < k; ++i) {
        const FreeParameter& f = free_[static_cast<std::size_t>(i)];
        const double v = f.from_unconstrained(r.x(i));
        const double e = se[static_cast<std::size_t>(i)];
        ctx.report(f.address, v);
        if (std::isfinite(e)) ctx.report(f.address + "_se", e);
        const bool at_bound = f.positive && r.x(i) < u0(i) - 30.0;
        ctx.report(f.address + "_at_bound", at_bound ? 1.0 : 0.0);
        std::string line = f.address + " = " + real_text(v);
        if (std::isfinite(e)) line += " +- " + real_text(e);
        if (at_bound) line += " [at its bound 0: the data do not support it]";
        line += " (start " + real_text(f.start) + ")";
        ctx.print(who + ": " + line);
        comments.push_back(line);
    }
    if (!se_problem.empty()) {
        ctx.print(who + ": no standard errors: " + se_problem);
        comments.push_back("no standard errors: " + se_problem);
    }
    const std::string summary = "log L " + real_text(llf) + " (start " + real_text(start_llf) +
                                "), AIC " + real_text(aic) + ", BIC " + real_text(bic) + ", " +
                                std::to_string(r.iterations) + " BFGS iterations";
    ctx.print(who + ": " + summary);
    comments.push_back(summary);
    // Which model is written, and why.
    const bool better = r.converged && llf >= start_llf;
    std::string choice;
    if (better)
        choice = "the fitted model is written: its log L is higher than the start model's by " +
                 real_text(llf - start_llf) + " (the same components and parameters)";
    else
        choice = "the start model is kept: " +
                 std::string(r.converged ? "the fit does not improve on it"
                                         : "the fit did not converge in " +
                                               std::to_string(r.iterations) + " iterations");
    ctx.report("fitted_model_written", better ? 1.0 : 0.0);
    ctx.print(who + ": " + choice);
    comments.push_back(choice);
    if (!better && !keep_start_) throw ProcessingError(who + ": " + choice + "; nothing written");
    if (!file_) return;
    const Value fitted = better ? model_at(r.x) : model_;
    try {
        estimation::model_from_value(fitted).validate(dt_);
    } catch (const Error& e) {
        throw ProcessingError(who + ": the fitted model is not usable (" + e.what() +
                              "); nothing written");
    }
    comments.push_back("provenance: " + provenance_);
    file_->write(model_fragment_text(comments, target_block_, target_param_, fitted));
    ctx.publish(*file_);
    ctx.print(who + ": model for " + target_block_ + "." + target_param_ + " written to " +
              file_->target().filename().string());
}

} // namespace sensorflow::identification
