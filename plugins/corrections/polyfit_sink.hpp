// `polyfit`: the calibration fit of paper section 2.2 ("parameters ... identified using a linear
// regression approach", "model of least possible complexity"): offset b(T) (and, with a
// reference-rate input, sensitivity k(T)) as polynomials in temperature, from a calibration
// recording, written as the TOML that temperature_correction reads.
//
// Model: a_m = b(T) + k(T) r + e, b and k of one order p chosen by BIC or a validation split.
// Bounded memory: for the largest candidate order the rows [x^0, r x^0, x^1, r x^1, ...] (or
// [x^0, x^1, ...] without reference) are reduced incrementally to an R factor
// (LeastSquaresAccumulator); every lower order is a column prefix, so one factor gives every
// candidate's fit, RSS and covariance. x = (T - T0) / 10 degC with T0 the first temperature (the
// mean is not known until the end); the coefficients are translated exactly to (T - t_ref) at the
// end, t_ref defaulting to the record's mean temperature, with their covariance.
#pragma once

#include "least_squares.hpp"

#include <sensorflow/sdk.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

namespace sensorflow::corrections {

inline std::string shortest(double v) {
    if (std::isnan(v)) return "nan";
    char buf[32];
    auto res = std::to_chars(buf, buf + sizeof buf, v);
    std::string s(buf, res.ptr);
    if (std::isfinite(v) && s.find_first_of(".e") == std::string::npos) s += ".0"; // a TOML float
    return s;
}

inline std::string toml_list(const std::vector<double>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (i) s += ", ";
        s += shortest(v[i]);
    }
    return s + "]";
}

class PolyfitSink final : public Block {
public:
    static constexpr int max_supported_order = 8;
    static constexpr double scale_degc = 10.0; ///< internal temperature scale of the columns

    static BlockSpec spec() {
        return BlockSpec("polyfit",
                         "Fits offset b(T) (and sensitivity k(T) when `reference` is connected) "
                         "as polynomials in (T - t_ref) by least squares (incremental QR, bounded "
                         "memory), selects the order by BIC or a validation split, and writes "
                         "the calibration TOML that temperature_correction reads.")
            .on_missing(MissingPolicy::skip,
                        "a sample with a missing signal, temperature or reference is left out "
                        "of the fit; the count is in the calibration file and the figures "
                        "(skipped_samples)")
            .input("in", "measured signal a_m during the calibration")
            .input("temperature", "sensor temperature", "degC")
            .optional_input("reference", "true signal (e.g. turntable rate), in in's unit")
            .param(ParamSpec::output_file("path", "calibration TOML to write").require())
            .param(ParamSpec::integer("max_order", "largest polynomial order tried")
                       .default_to(4)
                       .at_least(0)
                       .at_most(max_supported_order))
            .param(ParamSpec::integer("order", "fit exactly this order (no selection)")
                       .at_least(0)
                       .at_most(max_supported_order))
            .param(ParamSpec::string("selection",
                                     "bic (Bayesian information criterion on all samples) or "
                                     "validation (every validation_every-th sample held out; "
                                     "lowest held-out RMS wins; refit on all)")
                       .default_to("bic")
                       .one_of({"bic", "validation"}))
            .param(ParamSpec::integer("validation_every", "hold out one sample in this many")
                       .default_to(4)
                       .at_least(2))
            .param(ParamSpec::real("t_ref_degc",
                                   "centre of the polynomials (default: mean temperature)")
                       .in_unit("degC"));
    }

    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        reference_ = ctx.input_connected(2);
        fixed_ = p.has("order");
        max_order_ = static_cast<int>(fixed_ ? p.integer("order") : p.integer("max_order"));
        min_order_ = fixed_ ? max_order_ : 0;
        validation_ = !fixed_ && p.string("selection") == "validation";
        every_ = static_cast<std::uint64_t>(p.integer("validation_every"));
        if (p.has("t_ref_degc")) t_ref_ = p.real("t_ref_degc");
        group_ = reference_ ? 2 : 1;
        unit_ = ctx.input(0).unit;
        if (reference_) {
            const std::string& ru = ctx.input(2).unit;
            if (!ru.empty() && !unit_.empty() && ru != unit_)
                throw ConfigError("reference is in " + ru + " but the signal is in " + unit_,
                                  p.block_location(), "convert one of them with unit_convert");
        }
        // Too few points for the requested order, when the length is known beforehand.
        if (const auto& len = ctx.input(0).length) {
            const std::uint64_t needed = columns(min_order_) + 1;
            const std::uint64_t usable = validation_ ? *len - *len / every_ : *len;
            if (usable < needed)
                p.fail(fixed_ ? "order" : "max_order",
                       "the recording has " + std::to_string(*len) + " samples; an order-" +
                           std::to_string(min_order_) + " fit needs at least " +
                           std::to_string(needed) +
                           (validation_ ? " outside the validation set" : ""),
                       "lower the order or record longer");
        }
        out_.reset(p.string("path"));
        OutputFile::check_writable(out_.target(), p.where("path"));
        provenance_ = ctx.provenance();
        const std::size_t m = columns(max_order_);
        train_.emplace(m);
        if (validation_) held_out_.emplace(m);
        row_.assign(m, 0.0);
    }

    void process(ProcessContext& ctx) override {
        const auto a = ctx.in(0), t = ctx.in(1);
        const auto r = reference_ ? ctx.in(2) : std::span<const double>();
        const std::size_t m = row_.size();
        for (std::size_t i = 0; i < a.size(); ++i) {
            const double ref = reference_ ? r[i] : 0.0;
            if (!std::isfinite(a[i]) || !std::isfinite(t[i]) || !std::isfinite(ref)) {
                ++skipped_;
                continue;
            }
            if (n_ == 0) t0_ = t[i];
            const double x = (t[i] - t0_) / scale_degc;
            double power = 1.0;
            for (std::size_t j = 0; j < m; j += group_) {
                row_[j] = power;
                if (reference_) row_[j + 1] = power * ref;
                power *= x;
            }
            ++n_;
            // Temperature statistics (mean relative to T0: no loss for a large offset).
            const double d = t[i] - t0_;
            mean_dt_ += (d - mean_dt_) / static_cast<double>(n_);
            t_min_ = std::min(t_min_, t[i]);
            t_max_ = std::max(t_max_, t[i]);
            if (validation_ && (ctx.in_position(0) + i) % every_ == every_ - 1)
                held_out_->add(row_, a[i]);
            else
                train_->add(row_, a[i]);
        }
    }

    void finish(FinishContext& ctx) override;

private:
    struct Fit {
        int order = 0;
        Eigen::VectorXd c;   ///< in the scaled, T0-centred columns
        Eigen::MatrixXd cov; ///< their covariance
        double rss = 0.0;
        std::uint64_t n = 0;
    };

    std::size_t columns(int order) const { return group_ * static_cast<std::size_t>(order + 1); }

    /// Least-squares solution of the first columns(order) columns; nullopt when the design is
    /// rank deficient (e.g. the temperature hardly varies) or there are too few samples.
    std::optional<Fit> solve(LeastSquaresAccumulator& acc, int order) const;

    bool reference_ = false, fixed_ = false, validation_ = false;
    int max_order_ = 4, min_order_ = 0;
    std::size_t group_ = 1;
    std::uint64_t every_ = 4, n_ = 0, skipped_ = 0;
    std::optional<double> t_ref_;
    double t0_ = 0.0, mean_dt_ = 0.0;
    double t_min_ = std::numeric_limits<double>::infinity(),
           t_max_ = -std::numeric_limits<double>::infinity();
    std::string unit_, provenance_;
    std::optional<LeastSquaresAccumulator> train_, held_out_;
    std::vector<double> row_;
    OutputFile out_;
};

inline std::optional<PolyfitSink::Fit> PolyfitSink::solve(LeastSquaresAccumulator& acc,
                                                          int order) const {
    const std::size_t m = columns(order);
    if (acc.count() <= m) return std::nullopt;
    const Eigen::MatrixXd& full = acc.r();
    const Eigen::Index k = static_cast<Eigen::Index>(m);
    const Eigen::MatrixXd r = full.topLeftCorner(k, k).triangularView<Eigen::Upper>();
    const double largest = r.diagonal().cwiseAbs().maxCoeff();
    for (Eigen::Index j = 0; j < k; ++j)
        if (!(std::abs(r(j, j)) > 1e-10 * largest)) return std::nullopt;
    Fit f;
    f.order = order;
    f.n = acc.count();
    f.c = r.triangularView<Eigen::Upper>().solve(
        full.col(static_cast<Eigen::Index>(acc.columns())).head(k));
    f.rss = acc.rss(m);
    const Eigen::MatrixXd r_inv =
        r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(k, k));
    const double s2 = f.rss / static_cast<double>(f.n - m);
    f.cov = s2 * r_inv * r_inv.transpose();
    return f;
}

inline void PolyfitSink::finish(FinishContext& ctx) {
    // Order selection.
    struct Row {
        int order;
        double bic = std::numeric_limits<double>::quiet_NaN();
        double validation_rms = std::numeric_limits<double>::quiet_NaN();
        bool usable = false;
    };
    std::vector<Row> table;
    std::optional<Fit> best;
    double best_score = std::numeric_limits<double>::infinity();
    for (int p = min_order_; p <= max_order_; ++p) {
        Row row{p};
        const std::optional<Fit> f = solve(*train_, p);
        if (f) {
            row.usable = true;
            const double n = static_cast<double>(f->n);
            const double m = static_cast<double>(columns(p));
            row.bic = n * std::log(std::max(f->rss, std::numeric_limits<double>::min()) / n) +
                      m * std::log(n);
            double score = row.bic;
            if (validation_ && held_out_->count() > 0) {
                row.validation_rms =
                    std::sqrt(held_out_->sse(f->c) / static_cast<double>(held_out_->count()));
                score = row.validation_rms;
            }
            if (score < best_score) {
                best_score = score;
                best = f;
            }
        }
        table.push_back(row);
    }
    if (!best) {
        const std::uint64_t n = train_->count();
        if (n <= columns(min_order_))
            throw DataError("polyfit: " + std::to_string(n) +
                            " usable samples are too few for an order-" +
                            std::to_string(min_order_) + " fit (needs at least " +
                            std::to_string(columns(min_order_) + 1) + ")");
        throw DataError("polyfit: the temperature (or reference) varies too little to fit order " +
                        std::to_string(min_order_) + " (rank-deficient design, " +
                        std::to_string(n) + " samples)");
    }
    const int order = best->order;
    if (validation_) { // refit the chosen order on every sample
        train_->merge(*held_out_);
        best = solve(*train_, order);
        if (!best) throw DataError("polyfit: rank-deficient design on the full record");
    }

    // Translate from u = (T - T0) / s to x = T - t_ref: with d = t_ref - T0, u = (x + d) / s, so
    // c'_j = sum_{i >= j} c_i C(i, j) d^(i - j) / s^i, for offset and sensitivity groups alike.
    const double t_ref = t_ref_.value_or(t0_ + mean_dt_);
    const double d = t_ref - t0_;
    const Eigen::Index m = static_cast<Eigen::Index>(columns(order));
    Eigen::MatrixXd tr = Eigen::MatrixXd::Zero(m, m);
    for (int i = 0; i <= order; ++i)
        for (int j = 0; j <= i; ++j) {
            double binom = 1.0;
            for (int q = 0; q < j; ++q) binom = binom * (i - q) / (q + 1);
            const double v = binom * std::pow(d, i - j) / std::pow(scale_degc, i);
            for (std::size_t g = 0; g < group_; ++g)
                tr(static_cast<Eigen::Index>(group_ * j + g),
                   static_cast<Eigen::Index>(group_ * i + g)) = v;
        }
    const Eigen::VectorXd c = tr * best->c;
    const Eigen::MatrixXd cov = tr * best->cov * tr.transpose();
    std::vector<double> offset, offset_se, sens, sens_se;
    for (int i = 0; i <= order; ++i) {
        const Eigen::Index j = static_cast<Eigen::Index>(group_ * static_cast<std::size_t>(i));
        offset.push_back(c(j));
        offset_se.push_back(std::sqrt(cov(j, j)));
        if (reference_) {
            sens.push_back(c(j + 1));
            sens_se.push_back(std::sqrt(cov(j + 1, j + 1)));
        }
    }
    const double rms = std::sqrt(best->rss / static_cast<double>(best->n));

    std::string s;
    s += "# Temperature calibration written by sensorflow's polyfit sink.\n";
    s += "# Model: a = (a_m - b(T)) / k(T), b(T) = sum offset[i] (T - t_ref_degc)^i,\n";
    s += "#        k(T) = sum sensitivity[i] (T - t_ref_degc)^i; fitted by least squares (QR).\n";
    s += "# provenance: " + provenance_ + "\n";
    s += "[temperature_calibration]\n";
    s += "t_ref_degc = " + shortest(t_ref) + "\n";
    s += "temperature_unit = \"degC\"\n";
    s += "signal_unit = \"" + unit_ + "\"\n";
    s += "order = " + std::to_string(order) + "\n";
    s += "selection = \"" + std::string(fixed_ ? "fixed" : (validation_ ? "validation" : "bic")) +
         "\"\n";
    s += "samples = " + std::to_string(best->n) + "\n";
    s += "skipped_samples = " + std::to_string(skipped_) + "\n";
    s += "temperature_range_degc = [" + shortest(t_min_) + ", " + shortest(t_max_) + "]\n";
    s += "residual_rms = " + shortest(rms) + "  # " + unit_ + "\n";
    s += "offset = " + toml_list(offset) + "  # " + unit_ + " / degC^i\n";
    s += "offset_std_errors = " + toml_list(offset_se) + "\n";
    if (reference_) {
        s += "sensitivity = " + toml_list(sens) + "  # 1 / degC^i\n";
        s += "sensitivity_std_errors = " + toml_list(sens_se) + "\n";
    }
    s += "\n[temperature_calibration.order_selection]\n";
    std::vector<double> orders, bics, vrms;
    for (const Row& r : table) {
        orders.push_back(r.order);
        bics.push_back(r.bic);
        vrms.push_back(r.validation_rms);
    }
    s += "orders = " + toml_list(orders) + "\n";
    auto nan_free = [](std::vector<double> v) { // TOML has nan, but keep the lists plain
        for (double& x : v)
            if (std::isnan(x)) x = std::numeric_limits<double>::infinity();
        return v;
    };
    s += "bic = " + toml_list(nan_free(bics)) + "\n";
    if (validation_) s += "validation_rms = " + toml_list(nan_free(vrms)) + "\n";
    std::string text = s;
    for (std::size_t pos = 0; (pos = text.find("inf", pos)) != std::string::npos; pos += 4)
        text.replace(pos, 3, "+inf");
    out_.write(text);
    ctx.publish(out_);

    ctx.report("order", order);
    ctx.report("samples", static_cast<double>(best->n));
    ctx.report("skipped_samples", static_cast<double>(skipped_));
    ctx.report("residual_rms", rms, unit_);
    ctx.report("t_ref_degc", t_ref, "degC");
    for (int i = 0; i <= order; ++i) {
        const std::string per =
            i == 0 ? unit_ : unit_ + "/degC" + (i > 1 ? "^" + std::to_string(i) : "");
        ctx.report("offset_" + std::to_string(i), offset[static_cast<std::size_t>(i)], per);
        ctx.report("offset_se_" + std::to_string(i), offset_se[static_cast<std::size_t>(i)], per);
        if (reference_) {
            ctx.report("sensitivity_" + std::to_string(i), sens[static_cast<std::size_t>(i)]);
            ctx.report("sensitivity_se_" + std::to_string(i), sens_se[static_cast<std::size_t>(i)]);
        }
    }
    ctx.print("polyfit: order " + std::to_string(order) + " (" +
              (fixed_ ? "fixed" : (validation_ ? "validation split" : "BIC")) + "), " +
              std::to_string(best->n) + " samples, residual RMS " + shortest(rms) + " " + unit_ +
              ", written to " + out_.target().string());
}

} // namespace sensorflow::corrections
