// `allan`: Allan deviation of a rate recording at rest, the standard noise terms fitted to it,
// and the discrete-time noise model they imply, written as a parameter file in the
// docs/models.md syntax for an estimator (or a model_source) to include.
//
// Bounded memory, streaming: StreamingAllan accumulates the overlapping Allan (and optionally
// modified Allan and Hadamard) sums per cluster size as samples arrive, keeping only a ring of
// the last spans * max_cluster_size phase points (spans = 2, or 3 with modified/Hadamard).
// Memory: 16 bytes per ring entry, the ring a power of two >= spans * m_max + 4097 entries:
// 32 MiB with the default max_cluster_size = 2^19 (87 min at 100 Hz; every octave of 8 h at
// 100 Hz), whatever the recording's length. When the stream's length is known beforehand, m_max
// is also capped at length / min_disjoint_clusters, so short records use a small ring.
// Confidence intervals, EDF, the noise fit and its bootstrap are the analysis library's
// (allan_deviation.hpp, equivalent_dof.hpp, allan_noise_fit.hpp, allan_noise_bootstrap.hpp),
// applied to the accumulated curve exactly as allan_deviation() applies them.
#pragma once

#include "kalibr_export.hpp"
#include "linear_trend.hpp"
#include "model_fragment.hpp"

#include <sensorflow/identification/allan_deviation.hpp>
#include <sensorflow/identification/allan_noise_bootstrap.hpp>
#include <sensorflow/identification/allan_noise_fit.hpp>
#include <sensorflow/identification/equivalent_dof.hpp>
#include <sensorflow/identification/streaming_allan.hpp>
#include <sensorflow/sdk.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace sensorflow::identification {

class AllanSink final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec(
                   "allan",
                   "Overlapping Allan deviation (optionally modified Allan and Hadamard) with "
                   "EDF confidence intervals, a weighted NNLS fit of the noise terms, and the "
                   "implied noise model written as a parameter file in docs/models.md "
                   "syntax.\n\n"
                   "Streaming, bounded memory: per cluster size the squared difference terms "
                   "are summed as samples arrive; only the last 2 x max_cluster_size phase "
                   "points (3 x with modified/hadamard) are kept, in a ring of 16 bytes per "
                   "entry (32 MiB for the default 2^19). Cluster times: octaves (1, 2, 4, ... "
                   "samples), per_decade log-spaced, or cluster_times_s; the largest kept have "
                   "at least min_disjoint_clusters disjoint clusters. CSV columns: tau_s, m, "
                   "deviation, low, high (confidence interval), model_deviation (the fit), then "
                   "mdev/hdev with their intervals when asked. Noise terms (IEEE 952): "
                   "quantization Q [u s], angle random walk N [u/sqrt(Hz)], bias instability B "
                   "[u], rate random walk K [u/sqrt(s)], rate ramp R [u/s], and a Gauss-Markov "
                   "hump (sigma [u], tau [s]), u the input's unit; printed also per hour "
                   "(deg/sqrt(h), deg/h). Model file `[blocks.<target_block>.<target_param>]` "
                   "noise = white (N^2 fs), random_walk (q = K^2), gauss_markov (tau_s, sigma), "
                   "quantization as arma ma = [-1] (Q^2 fs^2), rate ramp as a ramp of slope R "
                   "with the sign of the recording's least-squares trend; bias "
                   "instability (flicker) has no finite state model and is left out (fit a "
                   "Gauss-Markov hump instead). Uncertainty: every fitted term gets a standard "
                   "error from `bootstrap` records drawn from the fitted model and fitted again "
                   "(the curve's points share their samples, so a least-squares covariance "
                   "would claim too much), and is flagged when at a bound (dropped, or a "
                   "correlation time at the end of its scan) or not identifiable (standard "
                   "error above the value, or dropped in a quarter of the records); the "
                   "weights are capped by the model discrepancy the curve's scatter does not "
                   "explain. export_path: the angle and rate random walks as Kalibr and "
                   "imu_utils read them. Constant or too-short records, infinite samples and "
                   "non-finite fits are errors; then no file is written.")
            .on_missing(MissingPolicy::skip,
                        "every cluster whose span (2m samples, 3m for mdev and hdev) holds a "
                        "missing sample is left out, so each cluster time averages the complete "
                        "clusters only; the confidence intervals take the complete samples as "
                        "the record length; the count is reported (missing_samples)")
            .input("in", "rate signal at rest (e.g. deg/s), uniformly sampled")
            .uniform_rate_only()
            .param(ParamSpec::output_file("path", "curve CSV to write").require())
            .param(ParamSpec::output_file("model_path",
                                          "parameter file with the fitted noise model (needs "
                                          "target_block)"))
            .param(ParamSpec::string("target_block", "block instance the model file configures"))
            .param(ParamSpec::string("target_param", "parameter of that block holding the model")
                       .default_to("model"))
            .param(ParamSpec::string("grid", "cluster-time grid: octave or per_decade (ignored "
                                             "with cluster_times_s)")
                       .default_to("octave")
                       .one_of({"octave", "per_decade"}))
            .param(ParamSpec::integer("points_per_decade", "per_decade grid density")
                       .default_to(10)
                       .at_least(1)
                       .at_most(100))
            .param(ParamSpec::reals("cluster_times_s",
                                    "explicit cluster times (rounded to whole samples)")
                       .in_unit("s")
                       .above(0))
            .param(ParamSpec::integer("max_cluster_size",
                                      "largest cluster size in samples (bounds the memory: 16 "
                                      "bytes x 2 or 3 x this)")
                       .default_to(524288)
                       .at_least(1)
                       .at_most(std::int64_t{1} << 28))
            .param(ParamSpec::integer("min_disjoint_clusters",
                                      "largest cluster times kept have at least this many "
                                      "disjoint clusters")
                       .default_to(4)
                       .at_least(2))
            .param(ParamSpec::real("confidence", "confidence of the intervals (0.683: 1 sigma)")
                       .default_to(0.683)
                       .above(0)
                       .below(1))
            .param(ParamSpec::boolean("modified", "also the modified Allan deviation")
                       .default_to(false))
            .param(ParamSpec::boolean("hadamard", "also the overlapping Hadamard deviation")
                       .default_to(false))
            .param(ParamSpec::boolean("fit", "fit the noise terms").default_to(true))
            .param(ParamSpec::strings("terms", "noise terms to fit: quantization, "
                                               "angle_random_walk, bias_instability, "
                                               "rate_random_walk, rate_ramp")
                       .default_to(Value(Value::Array{"quantization", "angle_random_walk",
                                                      "bias_instability", "rate_random_walk",
                                                      "rate_ramp"})))
            .param(ParamSpec::boolean("gauss_markov", "also fit a first-order Gauss-Markov hump")
                       .default_to(false))
            .param(ParamSpec::integer("bootstrap",
                                      "records drawn from the fitted model and fitted again for "
                                      "the terms' standard errors (parametric bootstrap; 0: "
                                      "none). Each costs about what the curve did")
                       .default_to(40)
                       .at_least(0))
            .param(ParamSpec::output_file("export_path",
                                          "YAML of the white noise and rate random walk as "
                                          "Kalibr and imu_utils read them (SI units), with the "
                                          "data-sheet forms"))
            .param(ParamSpec::integer("bootstrap_seed", "seed of the first bootstrap record")
                       .default_to(1)
                       .at_least(0));
    }

    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        check_target(p, "target_block", "target_param");
        rate_ = ctx.input(0).sample_rate_hz;
        if (!(rate_ > 0.0) || !std::isfinite(rate_))
            throw ConfigError("allan needs the input's sample rate (got " + real_text(rate_) + ")",
                              p.block_location());
        unit_ = ctx.input(0).unit;
        stream_ = ctx.input(0).name;
        name_ = ctx.instance_name();
        provenance_ = ctx.provenance();
        modified_ = p.boolean("modified");
        hadamard_ = p.boolean("hadamard");
        fit_ = p.boolean("fit");
        confidence_ = p.real("confidence");
        min_clusters_ = static_cast<std::size_t>(p.integer("min_disjoint_clusters"));
        spans_ = (modified_ || hadamard_) ? 3 : 2;
        target_param_ = p.string("target_param");
        if (p.has("model_path")) {
            if (!fit_) p.fail("model_path", "a model file needs the noise fit (fit = true)");
            if (!p.has("target_block"))
                p.fail("model_path", "a model file needs target_block",
                       "add target_block = \"<the estimator's instance name>\"");
            target_block_ = p.string("target_block");
            model_file_.emplace();
            model_file_->reset(p.string("model_path"));
            OutputFile::check_writable(model_file_->target(), p.where("model_path"));
        }
        fit_options_.quantization = fit_options_.angle_random_walk = false;
        fit_options_.bias_instability = fit_options_.rate_random_walk = false;
        fit_options_.rate_ramp = false;
        for (const Value& t : p.value("terms").as_array()) {
            const std::string& s = t.as_string();
            if (s == "quantization")
                fit_options_.quantization = true;
            else if (s == "angle_random_walk")
                fit_options_.angle_random_walk = true;
            else if (s == "bias_instability")
                fit_options_.bias_instability = true;
            else if (s == "rate_random_walk")
                fit_options_.rate_random_walk = true;
            else if (s == "rate_ramp")
                fit_options_.rate_ramp = true;
            else
                throw ConfigError("unknown noise term '" + s + "'", t.where(),
                                  "one of quantization, angle_random_walk, bias_instability, "
                                  "rate_random_walk, rate_ramp (and gauss_markov = true)");
        }
        fit_options_.gauss_markov = p.boolean("gauss_markov");
        if (p.has("export_path")) {
            if (!fit_ || !fit_options_.angle_random_walk || !fit_options_.rate_random_walk)
                p.fail("export_path", "the Kalibr file holds the angle and rate random walks",
                       "add angle_random_walk and rate_random_walk to terms");
            if (!si_rate(unit_))
                p.fail("export_path",
                       "the stream's unit '" + unit_ + "' is neither a rate nor an acceleration",
                       "give the source a unit: deg/s, rad/s, g or m/s^2");
            export_file_.emplace();
            export_file_->reset(p.string("export_path"));
            OutputFile::check_writable(export_file_->target(), p.where("export_path"));
        }
        bootstrap_.replicas = static_cast<std::size_t>(p.integer("bootstrap"));
        bootstrap_.seed = static_cast<std::uint64_t>(p.integer("bootstrap_seed"));
        if (bootstrap_.replicas == 1)
            p.fail("bootstrap", "one record has no spread",
                   "use 0 (none) or at least 2 (40: "
                   "standard errors to about 11 %)");
        fit_options_.rate_unit = unit_;

        // Candidate cluster sizes, up to m_max.
        std::size_t m_max = static_cast<std::size_t>(p.integer("max_cluster_size"));
        const auto& length = ctx.input(0).length;
        std::vector<std::size_t> sizes;
        if (p.has("cluster_times_s")) {
            explicit_ = true;
            for (double tau : p.reals("cluster_times_s")) {
                const double m = std::round(tau * rate_);
                if (m < 1.0)
                    p.fail("cluster_times_s", "cluster time " + real_text(tau) +
                                                  " s is shorter than one sample (" +
                                                  real_text(1.0 / rate_) + " s)");
                if (m > static_cast<double>(m_max))
                    p.fail("cluster_times_s",
                           "cluster time " + real_text(tau) + " s is " + real_text(m) +
                               " samples, above max_cluster_size = " + std::to_string(m_max),
                           "raise max_cluster_size (memory: 16 bytes x " + std::to_string(spans_) +
                               " x it)");
                sizes.push_back(static_cast<std::size_t>(m));
            }
            std::sort(sizes.begin(), sizes.end());
            sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
            if (length && sizes.back() * spans_ > *length)
                p.fail("cluster_times_s",
                       "the recording has " + std::to_string(*length) + " samples (" +
                           real_text(static_cast<double>(*length) / rate_) + " s); cluster time " +
                           real_text(sizes.back() / rate_) + " s needs " +
                           std::to_string(sizes.back() * spans_) + " samples",
                       "record longer or drop the longest cluster times");
        } else {
            if (length)
                m_max = std::min<std::size_t>(
                    m_max, std::max<std::size_t>(1, *length / std::max(spans_, min_clusters_)));
            AllanOptions o;
            o.grid = p.string("grid") == "octave" ? ClusterGrid::octave : ClusterGrid::per_decade;
            o.points_per_decade = static_cast<unsigned>(p.integer("points_per_decade"));
            sizes = cluster_size_grid(m_max, o);
        }
        if (ctx.dry_run()) return;
        allan_.emplace(sizes, modified_, hadamard_);
        curve_file_.reset(p.string("path"));
        OutputFile::check_writable(curve_file_.target(), p.where("path"));
    }

    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        for (std::size_t i = 0; i < in.size(); ++i) {
            if (is_missing(in[i])) continue;
            if (!std::isfinite(in[i]))
                throw DataError(
                    "allan: sample " + std::to_string(ctx.in_position(0) + i) +
                    " (t = " + real_text(static_cast<double>(ctx.in_position(0) + i) / rate_) +
                    " s) of '" + stream_ + "' is infinite; nothing written");
            min_ = std::min(min_, in[i]);
            max_ = std::max(max_, in[i]);
        }
        allan_->push(in);
        trend_.push(in);
    }

    void finish(FinishContext& ctx) override;

    std::vector<std::string> summary() const override {
        if (!allan_) return {};
        return {std::to_string(allan_->sizes().size()) + " candidate cluster sizes up to " +
                std::to_string(allan_->sizes().back()) + " samples; ring " +
                std::to_string(allan_->memory_bytes() >> 20) + " MiB"};
    }

private:
    AllanCurve make_curve(AllanKind kind) const;

    double rate_ = 0.0, confidence_ = 0.683;
    std::size_t min_clusters_ = 4, spans_ = 2;
    bool modified_ = false, hadamard_ = false, fit_ = true, explicit_ = false;
    std::string unit_, stream_, name_, provenance_, target_block_, target_param_;
    NoiseFitOptions fit_options_;
    BootstrapOptions bootstrap_;
    std::optional<StreamingAllan> allan_;
    LinearTrend trend_; // the rate ramp's sign
    double min_ = std::numeric_limits<double>::infinity(),
           max_ = -std::numeric_limits<double>::infinity();
    OutputFile curve_file_;
    std::optional<OutputFile> model_file_, export_file_;
};

inline AllanCurve AllanSink::make_curve(AllanKind kind) const {
    const std::uint64_t n = allan_->count();
    const std::size_t spans = clusters_per_term(kind);
    const std::size_t largest =
        explicit_ ? n / spans : std::max<std::size_t>(1, n / std::max(spans, min_clusters_));
    return curve_from_sums(*allan_, kind, rate_, confidence_, largest);
}

inline void AllanSink::finish(FinishContext& ctx) {
    const std::uint64_t n = allan_->count();
    const double duration = static_cast<double>(n) / rate_;
    const std::string who = "allan '" + name_ + "'";
    if (n < spans_)
        throw DataError(who + ": '" + stream_ + "' has " + std::to_string(n) +
                        " samples; even the shortest cluster time needs " + std::to_string(spans_) +
                        "; nothing written");
    if (explicit_ && allan_->sizes().back() * spans_ > n)
        throw DataError(who + ": the recording has " + std::to_string(n) + " samples (" +
                        real_text(duration) + " s); cluster time " +
                        real_text(static_cast<double>(allan_->sizes().back()) / rate_) +
                        " s needs " + std::to_string(allan_->sizes().back() * spans_) +
                        " samples; nothing written");
    if (allan_->missing() == n)
        throw DataError(who + ": every sample of '" + stream_ + "' is missing; nothing written");
    if (!(max_ > min_))
        throw DataError(who + ": all " + std::to_string(n) + " samples of '" + stream_ +
                        "' equal " + real_text(min_) +
                        " (a stuck sensor or a zero-filled file?); nothing written");
    const AllanCurve curve = make_curve(AllanKind::overlapping);
    std::optional<AllanCurve> mcurve, hcurve;
    if (modified_) mcurve = make_curve(AllanKind::modified);
    if (hadamard_) hcurve = make_curve(AllanKind::hadamard);
    for (const AllanPoint& pt : curve.points)
        if (!std::isfinite(pt.deviation) || !(pt.variance > 0.0))
            throw ProcessingError(who + ": Allan variance at tau = " + real_text(pt.tau_s) +
                                  " s came out " + real_text(pt.variance) + "; nothing written");

    std::optional<NoiseFitResult> fit;
    std::optional<NoiseFitBootstrap> uncertainty;
    if (fit_) {
        try {
            fit = fit_allan_noise(curve, fit_options_);
        } catch (const Error& e) {
            throw DataError(who + ": noise fit failed on " + std::to_string(curve.points.size()) +
                            " cluster times from " + real_text(duration) +
                            " s of data: " + e.what() + "; nothing written");
        }
        const NoiseTermValues& v = fit->values;
        for (double x :
             {v.quantization, v.angle_random_walk, v.bias_instability, v.rate_random_walk,
              v.rate_ramp, v.gauss_markov_sigma, v.gauss_markov_correlation_s})
            if (!std::isfinite(x))
                throw ProcessingError(who + ": the noise fit gave a non-finite term; nothing "
                                            "written");
        if (bootstrap_.replicas > 0) {
            try {
                uncertainty = bootstrap_noise_fit(curve, fit_options_, *fit, bootstrap_);
            } catch (const Error& e) {
                throw DataError(who + ": " + e.what() + "; nothing written");
            }
        }
    }

    // The curve.
    std::string s = "tau_s,m,deviation,low,high,model_deviation";
    if (mcurve) s += ",mdev,mdev_low,mdev_high";
    if (hcurve) s += ",hdev,hdev_low,hdev_high";
    s += "\n";
    auto add_point = [&](const std::optional<AllanCurve>& c, std::size_t k) {
        if (!c) return;
        if (k < c->points.size())
            s += "," + real_text(c->points[k].deviation) + "," +
                 real_text(c->points[k].deviation_low) + "," +
                 real_text(c->points[k].deviation_high);
        else
            s += ",nan,nan,nan";
    };
    for (std::size_t k = 0; k < curve.points.size(); ++k) {
        const AllanPoint& pt = curve.points[k];
        s += real_text(pt.tau_s) + "," + std::to_string(pt.m) + "," + real_text(pt.deviation) +
             "," + real_text(pt.deviation_low) + "," + real_text(pt.deviation_high) + "," +
             (fit ? real_text(fit->model_deviation[k]) : std::string("nan"));
        add_point(mcurve, k);
        add_point(hcurve, k);
        s += "\n";
    }
    curve_file_.write(s);

    ctx.report("samples", static_cast<double>(n));
    ctx.report("missing_samples", static_cast<double>(allan_->missing()));
    ctx.report("duration_s", duration, "s");
    if (allan_->missing() > 0)
        ctx.print(who + ": " + std::to_string(allan_->missing()) +
                  " missing samples; every cluster that touches one is left out");
    ctx.report("cluster_times", static_cast<double>(curve.points.size()));
    ctx.print(who + ": overlapping Allan deviation of '" + stream_ + "' at " +
              std::to_string(curve.points.size()) + " cluster times " +
              real_text(curve.points.front().tau_s) + " .. " +
              real_text(curve.points.back().tau_s) + " s from " + std::to_string(n) + " samples (" +
              real_text(duration / 3600.0) + " h); curve in " +
              curve_file_.target().filename().string());
    ctx.publish(curve_file_);
    if (!fit) return;

    // The terms, with their units.
    const std::string u = unit_.empty() ? "u" : unit_;
    std::vector<std::string> comments = {
        "written by sensorflow allan '" + name_ +
            "': noise terms fitted (weighted NNLS) to the "
            "overlapping Allan deviation of '" +
            stream_ + "'",
        std::to_string(n) + " samples at " + real_text(rate_) + " Hz (" +
            real_text(duration / 3600.0) + " h), rate unit " + u + ", " +
            std::to_string(curve.points.size()) + " cluster times " +
            real_text(curve.points.front().tau_s) + " .. " + real_text(curve.points.back().tau_s) +
            " s"};
    // Each quantity with its standard error and how well the curve determines it.
    auto describe = [&](FitQuantity q, const std::string& unit, std::string& line) {
        const std::string key = quantity_key(q);
        if (uncertainty) {
            const QuantityUncertainty& e = (*uncertainty)[q];
            ctx.report(key + "_std", e.standard_error, unit);
            ctx.report(key + "_dropped_fraction", e.dropped_fraction);
            line += " +- " + real_text(e.standard_error);
        }
        line += " " + unit;
        const bool bound = at_bound(curve, fit_options_, *fit, q);
        if (bound || uncertainty) {
            const Determination d =
                uncertainty ? (*uncertainty)[q].determination : Determination::at_bound;
            ctx.report(key + "_determined", d == Determination::determined ? 1.0 : 0.0);
            if (d != Determination::determined)
                line += std::string(" [") + determination_name(d) + "]";
        }
    };
    for (const ReportedNoiseTerm& t : fit->terms) {
        if (!t.fitted) continue;
        const auto q = static_cast<FitQuantity>(static_cast<int>(t.term));
        const std::string key = quantity_key(q);
        ctx.report(key, t.quantity.value, t.quantity.unit);
        std::string line = key + " = " + real_text(t.quantity.value);
        describe(q, t.quantity.unit, line);
        if (t.quantity.hourly_value) {
            ctx.report(key + "_hourly", *t.quantity.hourly_value, t.quantity.hourly_unit);
            line += " (" + real_text(*t.quantity.hourly_value) + " " + t.quantity.hourly_unit + ")";
        }
        ctx.print(who + ": " + line);
        comments.push_back(line);
    }
    const NoiseTermValues& v = fit->values;
    if (fit_options_.gauss_markov) {
        std::string line = "gauss_markov_sigma = " + real_text(v.gauss_markov_sigma);
        describe(FitQuantity::gauss_markov_sigma, u, line);
        line += ", gauss_markov_tau_s = " + real_text(v.gauss_markov_correlation_s);
        describe(FitQuantity::gauss_markov_correlation_time, "s", line);
        if (fit->gauss_markov_fitted) {
            ctx.report("gauss_markov_sigma", v.gauss_markov_sigma, u);
            ctx.report("gauss_markov_tau_s", v.gauss_markov_correlation_s, "s");
        }
        ctx.print(who + ": " + line);
        comments.push_back(line);
    }
    ctx.report("relative_discrepancy", fit->relative_discrepancy);
    std::string spread = "model discrepancy beyond the curve's scatter " +
                         real_text(100.0 * fit->relative_discrepancy) + " % (in variance)";
    if (uncertainty)
        spread += "; standard errors from " + std::to_string(uncertainty->replicas) +
                  " records drawn from the fitted model (parametric bootstrap, seed " +
                  std::to_string(bootstrap_.seed) + ")";
    ctx.print(who + ": " + spread);
    comments.push_back(spread);
    if (export_file_) {
        auto term = [&](FitQuantity q) {
            ExportedTerm t{quantity(v, q), std::nullopt};
            if (uncertainty) t.std_error = (*uncertainty)[q].standard_error;
            return t;
        };
        export_file_->write(kalibr_yaml(term(FitQuantity::angle_random_walk),
                                        term(FitQuantity::rate_random_walk), unit_, rate_,
                                        {comments.front(), "provenance: " + provenance_}));
        ctx.publish(*export_file_);
        ctx.print(who + ": Kalibr / imu_utils noise parameters written to " +
                  export_file_->target().filename().string());
    }
    ctx.report("weighted_residual_norm", fit->weighted_residual_norm);
    if (!model_file_) return;

    const DiscreteNoiseModel& d = fit->discrete;
    const double dt = 1.0 / rate_;
    std::vector<ComponentText> noise;
    if (v.angle_random_walk > 0.0)
        noise.push_back(
            ComponentText("white", "angle_random_walk").real("variance", d.white_variance));
    if (v.quantization > 0.0)
        noise.push_back(ComponentText("arma", "quantization")
                            .reals("ar", {})
                            .reals("ma", {-1.0})
                            .real("variance", d.quantization_angle_variance / (dt * dt)));
    if (v.rate_random_walk > 0.0)
        noise.push_back(ComponentText("random_walk", "rate_random_walk")
                            .real("q", v.rate_random_walk * v.rate_random_walk));
    if (fit->gauss_markov_fitted && v.gauss_markov_sigma > 0.0)
        noise.push_back(ComponentText("gauss_markov", "bias_gauss_markov")
                            .real("tau_s", v.gauss_markov_correlation_s)
                            .real("sigma", v.gauss_markov_sigma));
    if (v.rate_ramp > 0.0) {
        // The Allan variance gives R's size only; its sign is the recording's trend's.
        const double trend = trend_.slope_per_sample() * rate_;
        const double slope = trend < 0.0 ? -v.rate_ramp : v.rate_ramp;
        noise.push_back(ComponentText("ramp", "rate_ramp").reals("initial", {0.0, slope}));
        comments.push_back("rate ramp slope " + real_text(slope) + " " + u +
                           "/s: R with the sign of the recording's least-squares trend (" +
                           real_text(trend) + " " + u + "/s)");
    }
    const Value model = checked_model(noise, dt, who);
    const std::string u2 = "(" + u + ")^2";
    comments.push_back("discrete model for dt = " + real_text(dt) + " s: white variance " +
                       real_text(d.white_variance) + " " + u2 + ", random-walk step variance " +
                       real_text(d.random_walk_step_variance) + " " + u2 + ", Gauss-Markov phi " +
                       real_text(d.gauss_markov_phi) + " step variance " +
                       real_text(d.gauss_markov_step_variance) + " " + u2);
    if (v.bias_instability > 0.0)
        comments.push_back("bias instability B = " + real_text(v.bias_instability) + " " + u +
                           " is flicker noise, left out of the model (no finite state form)");
    comments.push_back("provenance: " + provenance_);
    model_file_->write(fragment_text(comments, target_block_, target_param_, model));
    ctx.publish(*model_file_);
    ctx.print(who + ": model with " + std::to_string(noise.size()) + " noise components for " +
              target_block_ + "." + target_param_ + " written to " +
              model_file_->target().filename().string());
}

} // namespace sensorflow::identification
