// `arma_fit` (the arma sink; `arma` is the simulator source): the paper's black-box identification
// of the offset's residual noise (sections 2.2 and 5): optional polynomial detrending (the paper
// removes the DC trend first), AR by Burg or Yule-Walker or ARMA by Hannan-Rissanen refined by
// exact maximum likelihood, the order chosen by BIC over p <= max_p, q <= max_q, residual whiteness
// (Ljung-Box, largest autocorrelation against 1.96/sqrt(n)); the model written as an `arma`
// component (docs/models.md syntax) in a parameter file. With `validate_with`, a model written
// before is evaluated on this recording (another batch): log-likelihood per sample,
// innovation-variance ratio, Ljung-Box p.
//
// Whole-record, bounded memory: samples stream into an unlinked spill file in the run's scratch
// folder; at the end at most `max_fit_samples` (default 200000) of them, the first ones, are
// read back for the fit (and for the validation): that is the largest record held in memory,
// 8 bytes per sample plus the fit's working copies (about 5 x). A longer recording is
// identified on its first max_fit_samples samples, and the report says so.
#pragma once

#include "arma_model_file.hpp"
#include "model_fragment.hpp"
#include "sample_spill.hpp"

#include <sensorflow/identification/ar_estimation.hpp>
#include <sensorflow/identification/arma_fit.hpp>
#include <sensorflow/identification/arma_state_space.hpp>
#include <sensorflow/identification/arma_validation.hpp>
#include <sensorflow/identification/autocorrelation.hpp>
#include <sensorflow/identification/polynomial_detrend.hpp>
#include <sensorflow/sdk.hpp>

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace sensorflow::identification {

class ArmaSink final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec(
                   "arma_fit",
                   "Identifies an AR/ARMA model of a recording at rest (order by BIC), checks "
                   "its residuals, writes it as an arma component for the estimator blocks, "
                   "and/or validates a model written before on this recording.\n\n"
                   "Steps: polynomial detrending of degree `detrend`, or the mean: removed "
                   "(sample), estimated with the coefficients by exact ML (ml), or taken as "
                   "zero; "
                   "method = ml: every ARMA(p,q), p <= max_p, q <= max_q, by Hannan-Rissanen "
                   "refined by exact maximum likelihood (Kalman filter), standard errors from "
                   "the numerical Hessian, three starts (HR, white noise, HR's AR alone) so that "
                   "a fit does not stop at a local maximum; method = burg or yule_walker: AR(p), "
                   "p <= max_p, scored by the exact likelihood (Yule-Walker on the textbook "
                   "autocovariance over n, Brockwell and Davis's and R's, or the adjusted one "
                   "over n - k). The lowest BIC (or AIC: `criterion`) wins, or the fixed order p, "
                   "q; the mean and a trend's coefficients count as parameters. Residual checks: "
                   "Ljung-Box statistic and p-value, largest |ACF| against "
                   "1.96/sqrt(n). Model file: [blocks.<target_block>.<target_param>] noise = "
                   "[ { type = \"arma\", ar = [...], ma = [...], variance = ... } ] (white when "
                   "p = q = 0). validate_with: the arma component of such a file is held fixed "
                   "and this recording (detrended the same way) filtered through it. Memory: "
                   "the record is spilled to the scratch folder and at most max_fit_samples "
                   "(the first) are read back. NaN samples, constant or too-short records, "
                   "failed or non-finite fits are errors, and no file is written.")
            .on_missing(MissingPolicy::skip,
                        "the model is fitted on the longest stretch without a missing sample "
                        "(an ARMA fit needs consecutive samples); the missing samples and the "
                        "stretch used are reported")
            .input("in", "signal at rest (e.g. a gyro offset, deg/s), uniformly sampled")
            .uniform_rate_only()
            .param(ParamSpec::output_file("path", "parameter file to write the model to (needs "
                                                  "target_block)"))
            .param(ParamSpec::string("target_block", "block instance the model file configures"))
            .param(ParamSpec::string("target_param", "parameter of that block holding the model")
                       .default_to("model"))
            .param(ParamSpec::string("component_name", "name of the written component")
                       .default_to("arma"))
            .param(ParamSpec::string("method", "ml (ARMA by HR + exact ML), burg or yule_walker "
                                               "(AR only)")
                       .default_to("ml")
                       .one_of({"ml", "burg", "yule_walker"}))
            .param(ParamSpec::integer("max_p", "largest AR order tried")
                       .default_to(3)
                       .at_least(0)
                       .at_most(12))
            .param(ParamSpec::integer("max_q", "largest MA order tried (ml only)")
                       .default_to(2)
                       .at_least(0)
                       .at_most(6))
            .param(ParamSpec::integer("p", "fit exactly this AR order (with q, no selection)")
                       .at_least(0)
                       .at_most(12))
            .param(ParamSpec::integer("q", "fit exactly this MA order (with p)")
                       .at_least(0)
                       .at_most(6))
            .param(ParamSpec::integer("detrend", "degree of the polynomial trend removed first "
                                                 "(-1: none beyond `mean`; 0 is the mean)")
                       .default_to(-1)
                       .at_least(-1)
                       .at_most(8))
            .param(ParamSpec::string("mean", "sample: the sample mean removed first; ml: "
                                             "estimated with the coefficients by exact maximum "
                                             "likelihood (method = ml); zero: the series is "
                                             "taken as zero-mean, nothing removed")
                       .default_to("sample")
                       .one_of({"sample", "ml", "zero"}))
            .param(ParamSpec::string("criterion", "order selection: bic or aic")
                       .default_to("bic")
                       .one_of({"bic", "aic"}))
            .param(ParamSpec::string("autocovariance",
                                     "Yule-Walker's autocovariance: textbook (sum over n, "
                                     "positive definite) or adjusted (over n - k)")
                       .default_to("textbook")
                       .one_of({"textbook", "adjusted"}))
            .param(ParamSpec::integer("whiteness_lags", "Ljung-Box lags (0: min(10, n/5) + p + q)")
                       .default_to(0)
                       .at_least(0))
            .param(ParamSpec::integer("max_fit_samples", "largest record held in memory for the "
                                                         "fit (the first samples)")
                       .default_to(200000)
                       .at_least(20))
            .param(ParamSpec::input_file("validate_with", "a model file written before (by an arma "
                                                          "sink) to validate on this recording"))
            .param(ParamSpec::string("validate_block",
                                     "block in validate_with (default: its only one)"))
            .param(ParamSpec::string("validate_component",
                                     "arma component in validate_with (default: its only one)"));
    }

    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        check_target(p, "target_block", "target_param");
        rate_ = ctx.input(0).sample_rate_hz;
        unit_ = ctx.input(0).unit;
        stream_ = ctx.input(0).name;
        name_ = ctx.instance_name();
        provenance_ = ctx.provenance();
        method_ = p.string("method");
        target_param_ = p.string("target_param");
        component_ = p.string("component_name");
        if (!bare_key(component_))
            p.fail("component_name", "not a name (letters, digits, _ and -)");
        detrend_ = static_cast<int>(p.integer("detrend"));
        mean_ = p.string("mean");
        criterion_ = p.string("criterion");
        adjusted_autocovariance_ = p.string("autocovariance") == "adjusted";
        if (detrend_ >= 0 && mean_ != "sample")
            p.fail("mean",
                   "detrend = " + std::to_string(detrend_) +
                       " removes the mean already (its polynomial includes it)",
                   "drop mean, or set detrend = -1");
        if (mean_ == "ml" && method_ != "ml")
            p.fail("mean", "an ML mean needs method = \"ml\" (" + method_ + " fits AR only)",
                   "use mean = \"sample\"");
        lags_ = static_cast<std::size_t>(p.integer("whiteness_lags"));
        max_fit_ = static_cast<std::uint64_t>(p.integer("max_fit_samples"));
        if (p.has("p") != p.has("q"))
            p.fail(p.has("p") ? "p" : "q",
                   "give both p and q for a fixed order (or neither for BIC selection)");
        fixed_ = p.has("p");
        max_p_ = static_cast<unsigned>(fixed_ ? p.integer("p") : p.integer("max_p"));
        max_q_ = static_cast<unsigned>(fixed_ ? p.integer("q") : p.integer("max_q"));
        if (method_ != "ml") {
            if (fixed_ && max_q_ > 0)
                p.fail("q", "method = " + method_ + " fits AR models only (q = 0)",
                       "use method = \"ml\"");
            max_q_ = 0;
        }
        if (!p.has("path") && !p.has("validate_with"))
            throw ConfigError("the arma sink has nothing to do", p.block_location(),
                              "give path (fit and write a model) and/or validate_with");
        open_model_output(p, "path", file_, target_block_);
        if (p.has("validate_with")) {
            const std::string vb = p.has("validate_block") ? p.string("validate_block") : "";
            const std::string vc =
                p.has("validate_component") ? p.string("validate_component") : "";
            try {
                validate_ = read_arma_model_file(p.string("validate_with"), vb, target_param_, vc);
            } catch (const ConfigError& e) {
                if (e.where().known() && e.where().line) throw;
                throw ConfigError(e.what(), p.where("validate_with"), e.hint());
            }
        }
        needed_ = minimum_samples_for(max_p_ + max_q_ + 1 + removed_parameters());
        if (const auto& len = ctx.input(0).length; len && *len < needed_ && file_)
            p.fail(fixed_ ? "p" : "max_p",
                   "the recording has " + std::to_string(*len) + " samples; ARMA(" +
                       std::to_string(max_p_) + "," + std::to_string(max_q_) + ") needs at least " +
                       std::to_string(needed_) + " (10 per parameter)",
                   "lower the orders or record longer");
        if (!ctx.dry_run()) spill_.open(ctx.scratch_dir());
    }

    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        for (std::size_t i = 0; i < in.size(); ++i) {
            if (is_missing(in[i])) { // the stretch ends; only valid samples are spilled
                ++missing_;
                if (run_ > longest_.length) longest_ = {spill_.size() - run_, run_, run_index_};
                run_ = 0;
                continue;
            }
            if (!std::isfinite(in[i]))
                throw DataError("arma_fit: sample " + std::to_string(ctx.in_position(0) + i) +
                                " of '" + stream_ + "' is infinite; nothing written");
            if (run_++ == 0) run_index_ = ctx.in_position(0) + i;
            spill_.push(in[i]);
        }
    }

    void finish(FinishContext& ctx) override;

private:
    struct Candidate {
        unsigned p = 0, q = 0;
        double llf = -std::numeric_limits<double>::infinity();
        double bic = std::numeric_limits<double>::infinity();
        double aic = std::numeric_limits<double>::infinity();
        std::string problem;
    };

    std::vector<double> prepared(std::vector<double> x, const std::string& who) const;
    // A trend's coefficients, or the mean, estimated before or with the fit (AIC/BIC count them).
    unsigned removed_parameters() const {
        return detrend_ >= 0 ? static_cast<unsigned>(detrend_ + 1) : (mean_ == "zero" ? 0 : 1);
    }
    std::string removed_text(double mean) const;
    ArmaFit fit_ar(std::span<const double> x, unsigned p) const;

    double rate_ = 0.0;
    std::string unit_, stream_, name_, provenance_, method_, target_block_, target_param_,
        component_;
    int detrend_ = -1;
    std::string mean_ = "sample", criterion_ = "bic";
    bool adjusted_autocovariance_ = false;
    bool fixed_ = false;
    unsigned max_p_ = 3, max_q_ = 2;
    std::size_t lags_ = 0, needed_ = 20;
    std::uint64_t max_fit_ = 200000;
    std::optional<ArmaFromFile> validate_;
    // Gaps: the fit uses the longest stretch without a missing sample.
    struct Stretch {
        std::uint64_t spill_offset = 0, length = 0, first_index = 0;
    };
    Stretch longest_;
    std::uint64_t run_ = 0, run_index_ = 0, missing_ = 0;
    SampleSpill spill_;
    std::optional<OutputFile> file_;
};

inline std::string ArmaSink::removed_text(double mean) const {
    if (detrend_ >= 0)
        return "after removing a degree-" + std::to_string(detrend_) + " polynomial trend";
    if (mean_ == "zero") return "taken as zero-mean (nothing removed)";
    return (mean_ == "ml" ? "maximum-likelihood mean " : "sample mean ") + real_text(mean) +
           " removed";
}

// Detrended, or (AR methods, sample mean) centred; the ML fit handles the mean itself.
inline std::vector<double> ArmaSink::prepared(std::vector<double> x, const std::string& who) const {
    if (detrend_ < 0) {
        if (method_ != "ml" && mean_ == "sample") {
            double mean = 0.0;
            for (double v : x) mean += v;
            mean /= static_cast<double>(x.size());
            for (double& v : x) v -= mean;
        }
        return x;
    }
    try {
        return detrend_polynomial(x, static_cast<unsigned>(detrend_), rate_).residuals;
    } catch (const Error& e) {
        throw DataError(who + ": detrending failed: " + e.what() + "; nothing written");
    }
}

// AR(p) by Burg or Yule-Walker, scored by the exact Gaussian likelihood at its own sigma2.
inline ArmaFit ArmaSink::fit_ar(std::span<const double> x, unsigned p) const {
    ArEstimate est;
    if (p > 0)
        est = method_ == "burg"
                  ? burg(x, p, false)
                  : yule_walker(x, p,
                                {adjusted_autocovariance_ ? AutocovarianceDenominator::adjusted
                                                          : AutocovarianceDenominator::mle,
                                 false});
    ArmaFit fit;
    fit.model.coefficients.ar = est.ar;
    const ArmaInnovations inn = arma_innovations(x, fit.model.coefficients);
    fit.model.sigma2 = p > 0 ? est.sigma2 : inn.concentrated_sigma2();
    fit.sample_count = x.size();
    fit.log_likelihood = inn.log_likelihood(fit.model.sigma2);
    const double k = static_cast<double>(p + 1 + removed_parameters());
    const double n = static_cast<double>(x.size());
    fit.bic = -2.0 * fit.log_likelihood + k * std::log(n);
    fit.aic = -2.0 * fit.log_likelihood + 2.0 * k;
    fit.converged = true;
    fit.standard_error_problem = method_ + " gives no standard errors";
    fit.standardized_residuals = inn.standardized(fit.model.sigma2);
    fit.whiteness = whiteness_diagnostics(fit.standardized_residuals, p, lags_);
    return fit;
}

inline void ArmaSink::finish(FinishContext& ctx) {
    const std::string who = "arma_fit '" + name_ + "'";
    if (run_ > longest_.length) longest_ = {spill_.size() - run_, run_, run_index_};
    const std::uint64_t total = longest_.length;
    if (missing_ > 0)
        ctx.print(who + ": " + std::to_string(missing_) +
                  " missing samples; fitted on the longest stretch without one: " +
                  std::to_string(longest_.length) + " samples from sample " +
                  std::to_string(longest_.first_index));
    ctx.report("missing_samples", static_cast<double>(missing_));
    if (total < needed_)
        throw DataError(
            who + ": '" + stream_ + "' has " + std::to_string(total) + " samples; " +
            (file_ ? "ARMA(" + std::to_string(max_p_) + "," + std::to_string(max_q_) + ")" +
                         (detrend_ >= 0 ? " after a degree-" + std::to_string(detrend_) + " detrend"
                                        : std::string())
                   : std::string("the validation")) +
            " needs at least " + std::to_string(needed_) + " (10 per parameter); nothing written");
    std::vector<double> raw = spill_.read(max_fit_, longest_.spill_offset);
    {
        double lo = raw[0], hi = raw[0];
        for (double v : raw) lo = std::min(lo, v), hi = std::max(hi, v);
        if (!(hi > lo))
            throw DataError(who + ": all samples of '" + stream_ + "' equal " + real_text(lo) +
                            " (a stuck sensor or a zero-filled file?); nothing written");
    }
    const std::vector<double> x = prepared(std::move(raw), who);
    const double n = static_cast<double>(x.size());
    ctx.report("samples", n);
    if (total > x.size())
        ctx.print(who + ": the recording has " + std::to_string(total) +
                  " samples; identified on the first " + std::to_string(x.size()) +
                  " (max_fit_samples)");
    const std::string u2 = unit_.empty() ? std::string() : "(" + unit_ + ")^2";

    if (validate_) {
        ArmaValidation v;
        try {
            v = validate_arma(validate_->model, x, lags_);
        } catch (const Error& e) {
            throw DataError(who + ": validation failed: " + e.what());
        }
        ctx.report("validation_log_likelihood_per_sample", v.log_likelihood_per_sample);
        ctx.report("validation_variance_ratio", v.variance_ratio);
        ctx.report("validation_ljung_box_q", v.whiteness.ljung_box.statistic);
        ctx.report("validation_ljung_box_p", v.whiteness.ljung_box.p_value);
        ctx.report("validation_max_abs_acf", v.whiteness.max_abs_autocorrelation);
        ctx.report("validation_acf_bound", v.whiteness.autocorrelation_bound);
        ctx.report("validation_white", v.whiteness.white ? 1.0 : 0.0);
        ctx.print(who + ": validation of ARMA(" + std::to_string(validate_->model.p()) + "," +
                  std::to_string(validate_->model.q()) + ") '" + validate_->component + "' on " +
                  std::to_string(v.sample_count) + " samples: log-likelihood " +
                  real_text(v.log_likelihood_per_sample) + " per sample, variance ratio " +
                  real_text(v.variance_ratio) +
                  ", Ljung-Box Q = " + real_text(v.whiteness.ljung_box.statistic) + " (" +
                  std::to_string(v.whiteness.ljung_box.lags) +
                  " lags), p = " + real_text(v.whiteness.ljung_box.p_value) + ", max |ACF| " +
                  real_text(v.whiteness.max_abs_autocorrelation) + " at lag " +
                  std::to_string(v.whiteness.lag_of_max) + " (bound " +
                  real_text(v.whiteness.autocorrelation_bound) + ")" +
                  (v.whiteness.white ? "" : ": the residuals are NOT white"));
    }
    if (!file_) return;

    // Fit.
    std::vector<Candidate> table;
    std::optional<ArmaFit> best;
    ArmaFitOptions options;
    if (detrend_ >= 0) {
        options.removed_parameters = removed_parameters();
    } else {
        options.mean = mean_ == "zero" ? ArmaMean::zero
                       : mean_ == "ml" ? ArmaMean::maximum_likelihood
                                       : ArmaMean::sample;
    }
    options.whiteness_lags = lags_;
    const bool by_aic = criterion_ == "aic";
    auto score = [&](const ArmaFit& f) { return by_aic ? f.aic : f.bic; };
    for (unsigned p = fixed_ ? max_p_ : 0; p <= max_p_; ++p)
        for (unsigned q = fixed_ ? max_q_ : 0; q <= max_q_; ++q) {
            Candidate c;
            c.p = p;
            c.q = q;
            try {
                ArmaFit f = method_ == "ml" ? fit_arma(x, p, q, options) : fit_ar(x, p);
                c.llf = f.log_likelihood;
                c.bic = f.bic;
                c.aic = f.aic;
                if (!std::isfinite(c.bic)) {
                    c.problem = "non-finite likelihood";
                } else if (!best || score(f) < score(*best)) {
                    best = std::move(f);
                }
            } catch (const Error& e) {
                c.problem = e.what();
            }
            table.push_back(c);
        }
    for (const Candidate& c : table)
        ctx.print(who + ":   ARMA(" + std::to_string(c.p) + "," + std::to_string(c.q) + ") " +
                  (c.problem.empty() ? "log L " + real_text(c.llf) + ", AIC " + real_text(c.aic) +
                                           ", BIC " + real_text(c.bic)
                                     : "failed: " + c.problem));
    std::size_t failed = 0;
    for (const Candidate& c : table) failed += c.problem.empty() ? 0 : 1;
    ctx.report("failed_candidates", static_cast<double>(failed));
    if (!best) {
        std::string why = table.empty() ? "" : table.front().problem;
        throw ProcessingError(who + ": every candidate fit failed (first: " + why +
                              "); nothing written");
    }
    const ArmaModel& m = best->model;
    std::vector<double> all = m.coefficients.ar;
    all.insert(all.end(), m.coefficients.ma.begin(), m.coefficients.ma.end());
    all.push_back(m.sigma2);
    for (double v : all)
        if (!std::isfinite(v))
            throw ProcessingError(who + ": the fit gave non-finite coefficients; nothing written");
    if (!(m.sigma2 > 0.0))
        throw ProcessingError(who + ": the fitted innovation variance is " + real_text(m.sigma2) +
                              "; nothing written");

    const WhitenessDiagnostics& w = best->whiteness;
    ctx.report("p", m.p());
    ctx.report("q", m.q());
    ctx.report("sigma2", m.sigma2, u2);
    ctx.report("log_likelihood", best->log_likelihood);
    ctx.report("bic", best->bic);
    ctx.report("aic", best->aic);
    ctx.report("mean", m.mean, unit_);
    ctx.report("ljung_box_q", w.ljung_box.statistic);
    ctx.report("ljung_box_p", w.ljung_box.p_value);
    ctx.report("max_abs_acf", w.max_abs_autocorrelation);
    ctx.report("acf_bound", w.autocorrelation_bound);
    ctx.report("residuals_white", w.white ? 1.0 : 0.0);
    const bool have_se = best->standard_errors.size() >= all.size();
    if (have_se && best->standard_errors.size() > all.size())
        ctx.report("mean_se", best->standard_errors.back(), unit_);
    auto coefficient_text = [&](const char* what, const std::vector<double>& c,
                                std::size_t offset) {
        std::string s;
        for (std::size_t i = 0; i < c.size(); ++i) {
            const std::string key = std::string(what) + "_" + std::to_string(i + 1);
            ctx.report(key, c[i]);
            s += " " + key + " = " + real_text(c[i]);
            if (have_se) {
                ctx.report(key + "_se", best->standard_errors[offset + i]);
                s += " (se " + real_text(best->standard_errors[offset + i]) + ")";
            }
        }
        return s;
    };
    const std::string coeffs = coefficient_text("ar", m.coefficients.ar, 0) +
                               coefficient_text("ma", m.coefficients.ma, m.p());
    const std::string order = "ARMA(" + std::to_string(m.p()) + "," + std::to_string(m.q()) + ")";
    const std::string by = by_aic ? " by AIC" : " by BIC";
    ctx.print(who + ": " + order + (fixed_ ? " (fixed)" : by) + " from " +
              std::to_string(x.size()) + " samples:" + coeffs +
              ", sigma2 = " + real_text(m.sigma2) + (u2.empty() ? "" : " " + u2));
    ctx.print(who + ": residuals: Ljung-Box Q = " + real_text(w.ljung_box.statistic) + " (" +
              std::to_string(w.ljung_box.lags) + " lags, " +
              std::to_string(w.ljung_box.degrees_of_freedom) +
              " dof), p = " + real_text(w.ljung_box.p_value) + "; max |ACF| " +
              real_text(w.max_abs_autocorrelation) + " at lag " + std::to_string(w.lag_of_max) +
              " against the 95% bound " + real_text(w.autocorrelation_bound) + " (" +
              std::to_string(w.lags_outside_bound) + " lags outside)" +
              (w.white ? "" : ": NOT white, consider higher orders"));

    std::vector<ComponentText> noise;
    if (m.p() == 0 && m.q() == 0)
        noise.push_back(ComponentText("white", component_).real("variance", m.sigma2));
    else
        noise.push_back(ComponentText("arma", component_)
                            .reals("ar", m.coefficients.ar)
                            .reals("ma", m.coefficients.ma)
                            .real("variance", m.sigma2));
    const Value model = checked_model(noise, 1.0 / rate_, who);
    std::vector<std::string> comments = {
        "written by sensorflow arma_fit '" + name_ + "': " + order + " of '" + stream_ + "'" +
            (fixed_ ? " (fixed order)"
                    : " chosen" + by + " over p <= " + std::to_string(max_p_) +
                          ", q <= " + std::to_string(max_q_)) +
            ", method " + method_,
        std::to_string(x.size()) + " samples at " + real_text(rate_) + " Hz, " +
            removed_text(m.mean) +
            (unit_.empty() ? std::string() : ", unit " + unit_ + ", variance in " + u2),
        "y_k = sum ar_i y_{k-i} + e_k + sum ma_j e_{k-j}, var(e) = variance" + coeffs,
        "log-likelihood " + real_text(best->log_likelihood) + ", AIC " + real_text(best->aic) +
            ", BIC " + real_text(best->bic) + "; Ljung-Box p = " + real_text(w.ljung_box.p_value) +
            ", max |ACF| " + real_text(w.max_abs_autocorrelation) + " (bound " +
            real_text(w.autocorrelation_bound) + ")",
        "provenance: " + provenance_};
    file_->write(fragment_text(comments, target_block_, target_param_, model));
    ctx.publish(*file_);
    ctx.print(who + ": model for " + target_block_ + "." + target_param_ + " written to " +
              file_->target().filename().string());
}

} // namespace sensorflow::identification
