// The pseudo-model extended Kalman filter (Marselli et al., section 4): a sensor reads
// z = k a + b + v, with sensitivity k, offset b and white measurement noise v (variance R), and no
// model of the signal a exists. The state is x = [k, o, a]: the sensitivity, the offset model's
// states o (any noise components of a Model: ARMA, integrated random walk, Gauss-Markov...;
// b = H_o o) and one signal state a whose state equation comes from the measurement:
//
//     a_{k+1} = (z_k - H_o o_k) / k_k + w_k,        w_k ~ N(0, q_a)   (the signal process noise)
//     k_{k+1} = k_k + u_k,                          u_k ~ N(0, q_k)   (0: constant sensitivity)
//     o_{k+1} = Phi_o o_k + e_k,                    e_k ~ N(0, Q_o)
//     z_k     = k_k a_k + H_o o_k + v_k.
//
// Noise correlation. Substituting z_k shows what the signal equation states: a_{k+1} = a_k +
// v_k / k_k + w_k. The signal's process noise contains the measurement noise of the same step, so
// process and measurement noise are correlated, C = Cov(w~_k, v_k) = e_a R / k. The
// correlated-noise filter (Anderson & Moore, Optimal Filtering, sec. 5.5; Simon, Optimal State
// Estimation, sec. 7.1) decorrelates it by adding C R^-1 (z_k - h(x_k) - v_k) = 0 to the
// transition: after the ordinary measurement update at k, predict with F~ = F - C R^-1 H, input C
// R^-1 z_k and process noise Q~ = Q - C R^-1 C'. For the pseudo-model this is exactly the paper's
// form: a^-_{k+1} = (z_k - H_o o^+_k) / k^+_k, whose Jacobian row is [-(z_k - b^+_k) / k^2, -H_o /
// k, 0], and the signal's process noise reduces to q_a alone (R / k^2 + q_a - R / k^2). That is
// what is implemented with `NoiseCorrelation::modelled`. `ignored` keeps the same prediction but
// adds R / k^2 to the signal's process noise as if v_k / k were independent of v_k: it
// double-counts the noise, and tests show its NIS and its covariance disagree with the errors it
// makes.
//
// Adaptation (beyond the paper, whose conclusion asks for adaptive models): with an adaptive gate,
// a sample whose innovation is improbable under the nominal noise (NIS above the gate) is taken
// as a change of the signal, and its update uses a larger signal process noise. The static
// attenuation stays that of the fixed filter (the gate rarely opens on noise), the response to a
// step is fast.
//
// When z_k is missing there is nothing to decorrelate with: the prediction is the random walk
// a_{k+1} = a_k with process noise q_a + R / k^2. The first sample has no previous measurement
// either, and starts from the signal's initial mean and variance.
//
// Speed. The prediction uses the structure: the columns of F for a are zero (except on a missing
// sample), so P^- = F P F' + Q is computed block-wise on [k, o] and the a row; the update is a
// scalar one, computed as the symmetric rank-one downdate P - (P H')(P H')' / S (algebraically the
// Joseph form for the optimal gain) on one triangle, mirrored so that P stays exactly symmetric.
// Sizes up to 8 states are fixed-size (fixed_sizes.hpp); nothing allocates per sample.
#pragma once

#include "sensorflow/errors.hpp"
#include "sensorflow/estimation/discretization_cache.hpp"
#include "sensorflow/estimation/fixed_sizes.hpp"
#include "sensorflow/estimation/model.hpp"
#include "sensorflow/estimation/output_size.hpp"

#include <cmath>
#include <initializer_list>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace sensorflow::estimation {

enum class NoiseCorrelation { modelled, ignored };

struct PseudoModelOptions {
    double dt =
        1.0; ///< sample period (s) of a regular stream, and of the step into the first sample
    double t0 = 0.0;                       ///< time (s) of the first sample of a regular stream
    double sensitivity = 1.0;              ///< k0, in measurement unit per signal unit
    double sensitivity_variance = 0.0;     ///< P0 of k (0: known)
    double sensitivity_q = 0.0;            ///< random-walk density of k, per second (0: constant)
    double signal_variance_per_step = 0.0; ///< q_a per step...
    double signal_q = 0.0;                 ///< ...plus a density (unit^2/s) times the step
    double signal_initial = 0.0;           ///< a0
    std::optional<double> signal_initial_variance{}; ///< default: the model's default variance
    /// R; default: the white-noise components of the offset model.
    std::optional<double> measurement_variance{};
    NoiseCorrelation correlation = NoiseCorrelation::modelled;
    /// Innovation-gated adaptation (beyond the paper): a sample whose NIS under the nominal noise
    /// exceeds this gate is taken as a change of the signal, and its update uses the signal
    /// process noise `adaptive_signal_variance` instead. 0: off.
    double adaptive_gate = 0.0;
    double adaptive_signal_variance = 0.0; ///< per step, unit^2
    std::size_t cache_size = 4; ///< distinct sample periods kept discretized (irregular streams)
};

/// Where run() writes per-sample results (empty spans are skipped). n = state size.
struct PseudoModelOutputs {
    std::span<double> state{};      ///< n: [k, o..., a] after the update
    std::span<double> covariance{}; ///< n*n, row after row
    std::span<double> signal{}, signal_std{};
    std::span<double> offset{}, offset_std{}; ///< b = H_o o and its standard deviation
    std::span<double> sensitivity{}, sensitivity_std{};
    std::span<double> innovation{}, innovation_variance{}; ///< NaN where z is missing
    std::span<double> nis{};                               ///< NaN where z is missing
    std::span<double> log_likelihood{};                    ///< 0 where z is missing
};

class PseudoModelFilter {
public:
    virtual ~PseudoModelFilter() = default;
    /// State size: 1 (sensitivity) + the offset model's states + 1 (signal).
    virtual std::size_t state_size() const = 0;
    /// One measurement per sample (NaN = missing); timestamps (s, increasing) for irregular
    /// streams, empty for t = t0 + k dt.
    virtual void run(std::span<const double> z, const PseudoModelOutputs& out = {},
                     std::span<const double> timestamps = {}) = 0;
    virtual Vector state() const = 0;
    virtual Matrix covariance() const = 0;
    virtual std::size_t samples() const = 0;
    virtual const Model& offset_model() const = 0;
    virtual double measurement_variance() const = 0;
    virtual std::size_t discretizations() const = 0;
    /// Samples whose update used the adaptive signal noise (PseudoModelOptions::adaptive_gate).
    virtual std::size_t adaptations() const = 0;
    /// State names: "sensitivity", the offset model's "component.state"s, "signal".
    std::vector<std::string> state_names() const {
        std::vector<std::string> names{"sensitivity"};
        for (auto& s : offset_model().state_names()) names.push_back(s);
        names.push_back("signal");
        return names;
    }
};

namespace detail {

/// N: total states (Eigen::Dynamic above 8).
template <int N>
class PseudoModelImpl final : public PseudoModelFilter {
    static constexpr int S = N == Eigen::Dynamic ? Eigen::Dynamic : N - 1; // [k, o]
    static constexpr int O = N == Eigen::Dynamic ? Eigen::Dynamic : N - 2; // o
    using StateVector = Eigen::Matrix<double, N, 1>;
    using StateMatrix = Eigen::Matrix<double, N, N>;
    using SubRow = Eigen::Matrix<double, 1, S>;
    using OffsetRow = Eigen::Matrix<double, 1, O>;
    using OffsetVector = Eigen::Matrix<double, O, 1>;

public:
    PseudoModelImpl(const Model& offset, const PseudoModelOptions& options, double r)
        : model_(offset)
        , options_(options)
        , cache_(model_, options.cache_size)
        , no_(static_cast<Eigen::Index>(model_.state_size()))
        , ns_(no_ + 1)
        , n_(no_ + 2)
        , r_(r) {
        x_.resize(n_);
        p_.resize(n_, n_);
        j_.resize(ns_);
        pj_.resize(ns_);
        h_o_.resize(no_);
        phi_o_.resize(no_, no_);
        q_o_.resize(no_, no_);
        oo_.resize(no_, no_);
        ko_.resize(no_);
        xo_.resize(no_);
        prev_h_o_.resize(no_);
        h_.resize(n_);
        pht_.resize(n_);
        h_dyn_.resize(1, no_);

        x0_ = StateVector::Zero(n_);
        p0_ = StateMatrix::Zero(n_, n_);
        x0_(0) = options.sensitivity;
        p0_(0, 0) = options.sensitivity_variance;
        if (no_ > 0) {
            x0_.segment(1, no_) = model_.initial_mean();
            p0_.block(1, 1, no_, no_) = model_.initial_covariance(options.dt);
        }
        x0_(n_ - 1) = options.signal_initial;
        p0_(n_ - 1, n_ - 1) =
            options.signal_initial_variance.value_or(model_.default_initial_variance());
        load_offset_row(options.t0);
        prev_h_o_ = h_o_;
        load_transition(options.dt);
        reset();
    }
    PseudoModelImpl(const PseudoModelImpl&) = delete;
    PseudoModelImpl& operator=(const PseudoModelImpl&) = delete;

    std::size_t state_size() const override { return static_cast<std::size_t>(n_); }
    Vector state() const override { return x_; }
    Matrix covariance() const override { return p_; }
    std::size_t samples() const override { return samples_; }
    const Model& offset_model() const override { return model_; }
    double measurement_variance() const override { return r_; }
    std::size_t discretizations() const override { return cache_.computations(); }
    std::size_t adaptations() const override { return adaptations_; }

    void reset() {
        x_ = x0_;
        p_ = p0_;
        samples_ = 0;
        have_last_t_ = false;
        have_prev_z_ = false;
    }

    void run(std::span<const double> z, const PseudoModelOutputs& out,
             std::span<const double> timestamps) override {
        const std::size_t count = z.size();
        const auto n = static_cast<std::size_t>(n_);
        if (!timestamps.empty() && timestamps.size() != count)
            throw std::invalid_argument("pseudo-model got " + std::to_string(timestamps.size()) +
                                        " timestamps for " + std::to_string(count) + " samples");
        require_output_size(out.state, count, n, "pseudo-model", "state");
        require_output_size(out.covariance, count, n * n, "pseudo-model", "covariance");
        using Named = std::pair<std::span<double>, const char*>;
        for (const Named& e :
             std::initializer_list<Named>{{out.signal, "signal"},
                                          {out.signal_std, "signal_std"},
                                          {out.offset, "offset"},
                                          {out.offset_std, "offset_std"},
                                          {out.sensitivity, "sensitivity"},
                                          {out.sensitivity_std, "sensitivity_std"},
                                          {out.innovation, "innovation"},
                                          {out.innovation_variance, "innovation_variance"},
                                          {out.nis, "nis"},
                                          {out.log_likelihood, "log_likelihood"}})
            require_output_size(e.first, count, 1, "pseudo-model", e.second);

        const bool time_varying = model_.time_varying_output();
        const bool needs_dt =
            model_.depends_on_dt() || options_.signal_q != 0.0 || options_.sensitivity_q != 0.0;
        const bool want_llf = !out.log_likelihood.empty();
        constexpr double nan = std::numeric_limits<double>::quiet_NaN();
        const Eigen::Index a = n_ - 1;
        for (std::size_t k = 0; k < count; ++k) {
            const std::size_t sample = samples_;
            double t = options_.t0 + static_cast<double>(sample) * options_.dt;
            double dt = options_.dt;
            if (!timestamps.empty()) {
                t = timestamps[k];
                if (!std::isfinite(t) || (have_last_t_ && !(t > last_t_)))
                    throw DataError("sample " + std::to_string(sample) + ": timestamp " +
                                    std::to_string(t) + " does not follow " +
                                    std::to_string(last_t_) +
                                    " (timestamps must be finite and increasing)");
                if (have_last_t_) dt = t - last_t_;
                if (needs_dt) load_transition(dt);
                last_t_ = t;
                have_last_t_ = true;
            }
            if (time_varying) load_offset_row(t);
            predict(sample);

            const double zk = z[k];
            double nis = nan, llf = 0.0, innovation = nan, s = nan;
            if (!std::isnan(zk)) {
                const double kk = x_(0);
                const double b = no_ > 0 ? h_o_.dot(offset_states()) : 0.0;
                innovation = zk - (kk * x_(a) + b);
                h_(0) = x_(a);
                if (no_ > 0) h_.template segment<O>(1, no_) = h_o_.transpose();
                h_(a) = kk;
                pht_.noalias() = p_ * h_;
                s = h_.dot(pht_) + r_;
                if (!(s > 0.0) || !std::isfinite(s))
                    throw ProcessingError("sample " + std::to_string(sample) +
                                          ": the pseudo-model's innovation variance is " +
                                          std::to_string(s) + " (the filter diverged)");
                if (options_.adaptive_gate > 0.0 &&
                    innovation * innovation > options_.adaptive_gate * s &&
                    options_.adaptive_signal_variance > q_a_) {
                    // P_aa += extra changes P H' only in its signal entry, and S by extra H_a^2.
                    const double extra = options_.adaptive_signal_variance - q_a_;
                    p_(a, a) += extra;
                    pht_(a) += extra * h_(a);
                    s += extra * h_(a) * h_(a);
                    ++adaptations_;
                }
                const double inv_s = 1.0 / s;
                x_.noalias() += pht_ * (innovation * inv_s);
                // One triangle, mirrored: P stays exactly symmetric. The bound is a constant for
                // fixed sizes, so the compiler unrolls the loops.
                const Eigen::Index states = N == Eigen::Dynamic ? n_ : N;
                for (Eigen::Index j = 0; j < states; ++j) {
                    const double scaled = pht_(j) * inv_s;
                    for (Eigen::Index i = 0; i <= j; ++i) {
                        p_(i, j) -= pht_(i) * scaled;
                        p_(j, i) = p_(i, j);
                    }
                }
                nis = innovation * innovation * inv_s;
                if (want_llf) llf = -0.5 * (std::log(2.0 * std::numbers::pi) + std::log(s) + nis);
                if (!(std::abs(x_(0)) > 0.0) || !std::isfinite(x_(0)))
                    throw ProcessingError(
                        "sample " + std::to_string(sample) + ": the sensitivity estimate reached " +
                        std::to_string(x_(0)) + "; the pseudo-model divides by it");
                prev_z_ = zk;
                have_prev_z_ = true;
            } else {
                have_prev_z_ = false;
            }
            if (time_varying) prev_h_o_ = h_o_;
            ++samples_;
            write(out, k, innovation, s, nis, llf);
        }
    }

private:
    void load_transition(double dt) {
        if (std::abs(dt - loaded_dt_) <= DiscretizationCache::same_period * dt) return;
        if (no_ > 0) {
            const DiscretizationCache::Entry& e = cache_.get(dt);
            phi_o_ = e.phi;
            q_o_ = e.q;
        }
        q_k_ = options_.sensitivity_q * dt;
        q_a_ = options_.signal_variance_per_step + options_.signal_q * dt;
        loaded_dt_ = dt;
    }

    void load_offset_row(double t) {
        if (no_ == 0) return;
        model_.measurement_matrix(t, h_dyn_);
        h_o_ = h_dyn_;
    }

    /// The offset states o, a fixed-size segment of x when N is fixed.
    auto offset_states() { return x_.template segment<O>(1, no_); }

    void predict(std::size_t sample) {
        const Eigen::Index a = n_ - 1;
        const double kk = x_(0);
        const double inv_k = 1.0 / kk; // one division: they dominate a step's cost
        const bool from_measurement = have_prev_z_;
        // The signal's Jacobian row over [k, o] (zero for the random-walk fallback).
        double a_next = x_(a), f_aa = 1.0, q_aa = q_a_;
        if (from_measurement) {
            const double b = no_ > 0 ? prev_h_o_.dot(offset_states()) : 0.0;
            a_next = (prev_z_ - b) * inv_k;
            j_(0) = -a_next * inv_k;
            if (no_ > 0) j_.template segment<O>(1, no_) = prev_h_o_ * -inv_k;
            f_aa = 0.0;
            if (options_.correlation == NoiseCorrelation::ignored) q_aa += r_ * inv_k * inv_k;
        } else {
            j_.setZero();
            q_aa += r_ * inv_k * inv_k;
        }
        if (!std::isfinite(a_next))
            throw ProcessingError("sample " + std::to_string(sample) +
                                  ": the pseudo-model's signal prediction is not finite");

        // F = [1 0 0; 0 Phi_o 0; J f_aa]: the [k, o] block is block-diagonal and the signal row
        // is J. Blocks have compile-time sizes when N is fixed (S = N - 1, O = N - 2).
        auto p_ss = p_.template topLeftCorner<S, S>(ns_, ns_);
        auto p_sa = p_.template topRightCorner<S, 1>(ns_, 1);
        // P_sa' = F_ss (P_ss J' + P_sa f_aa); P_aa' = J P_ss J' + 2 f_aa J P_sa + f_aa^2 P_aa + q.
        pj_.noalias() = p_ss * j_.transpose();
        const double p_aa = p_(a, a);
        const double jpsa = j_.dot(p_sa.col(0));
        const double new_aa = j_.dot(pj_) + 2.0 * f_aa * jpsa + f_aa * f_aa * p_aa + q_aa;
        pj_ += f_aa * p_sa.col(0);
        p_(0, a) = pj_(0);
        p_(0, 0) += q_k_;
        if (no_ > 0) {
            auto p_oo = p_.template block<O, O>(1, 1, no_, no_);
            p_.template block<O, 1>(1, a, no_, 1).noalias() =
                phi_o_ * pj_.template segment<O>(1, no_);
            ko_.noalias() = p_.template block<1, O>(0, 1, 1, no_) * phi_o_.transpose();
            p_.template block<1, O>(0, 1, 1, no_) = ko_;
            p_.template block<O, 1>(1, 0, no_, 1) = ko_.transpose();
            oo_.noalias() = phi_o_ * p_oo;
            p_oo.noalias() = oo_ * phi_o_.transpose();
            p_oo += q_o_;
        }
        p_.template bottomLeftCorner<1, S>(1, ns_) = p_sa.transpose();
        p_(a, a) = new_aa;

        if (no_ > 0) {
            xo_.noalias() = phi_o_ * offset_states();
            offset_states() = xo_;
        }
        x_(a) = a_next;
    }

    void write(const PseudoModelOutputs& out, std::size_t k, double innovation, double s,
               double nis, double llf) {
        const auto n = static_cast<std::size_t>(n_);
        const Eigen::Index a = n_ - 1;
        if (!out.state.empty())
            for (std::size_t i = 0; i < n; ++i)
                out.state[k * n + i] = x_(static_cast<Eigen::Index>(i));
        if (!out.covariance.empty())
            for (Eigen::Index i = 0; i < n_; ++i)
                for (Eigen::Index j = 0; j < n_; ++j)
                    out.covariance[k * n * n + static_cast<std::size_t>(i * n_ + j)] = p_(i, j);
        if (!out.signal.empty()) out.signal[k] = x_(a);
        if (!out.signal_std.empty()) out.signal_std[k] = std::sqrt(std::max(0.0, p_(a, a)));
        if (!out.sensitivity.empty()) out.sensitivity[k] = x_(0);
        if (!out.sensitivity_std.empty())
            out.sensitivity_std[k] = std::sqrt(std::max(0.0, p_(0, 0)));
        if (!out.offset.empty()) out.offset[k] = no_ > 0 ? h_o_.dot(offset_states()) : 0.0;
        if (!out.offset_std.empty())
            out.offset_std[k] =
                no_ > 0 ? std::sqrt(std::max(0.0, (h_o_ * p_.template block<O, O>(1, 1, no_, no_) *
                                                   h_o_.transpose())(0, 0)))
                        : 0.0;
        if (!out.innovation.empty()) out.innovation[k] = innovation;
        if (!out.innovation_variance.empty()) out.innovation_variance[k] = s;
        if (!out.nis.empty()) out.nis[k] = nis;
        if (!out.log_likelihood.empty()) out.log_likelihood[k] = llf;
    }

    Model model_;
    PseudoModelOptions options_;
    DiscretizationCache cache_;
    Eigen::Index no_, ns_, n_;
    double r_;
    double q_a_ = 0.0;
    StateVector x_, x0_;
    StateMatrix p_, p0_;
    Eigen::Matrix<double, O, O> phi_o_, q_o_, oo_;
    OffsetRow ko_;
    OffsetVector xo_;
    double q_k_ = 0.0;
    SubRow j_;
    Eigen::Matrix<double, S, 1> pj_;
    OffsetRow h_o_, prev_h_o_;
    Matrix h_dyn_;
    Eigen::Matrix<double, N, 1> h_, pht_;
    double loaded_dt_ = std::numeric_limits<double>::quiet_NaN();
    std::size_t samples_ = 0, adaptations_ = 0;
    double last_t_ = 0.0, prev_z_ = 0.0;
    bool have_last_t_ = false, have_prev_z_ = false;
};

template <int N>
std::unique_ptr<PseudoModelFilter>
make_sized_pseudo_model(const Model& offset, const PseudoModelOptions& options, double r) {
    if constexpr (N > max_fixed_states) {
        return std::make_unique<PseudoModelImpl<Eigen::Dynamic>>(offset, options, r);
    } else {
        if (offset.state_size() + 2 == static_cast<std::size_t>(N))
            return std::make_unique<PseudoModelImpl<N>>(offset, options, r);
        return make_sized_pseudo_model<N + 1>(offset, options, r);
    }
}

} // namespace detail

/// Checks the offset model and the options (ConfigError naming what is wrong, at the model's
/// location) and builds the filter: fixed-size up to max_fixed_states states in all, dynamic
/// above (see fixed_sizes.hpp for where it is compiled).
#if defined(SENSORFLOW_ESTIMATION_DECLARE_FILTERS_ONLY)
std::unique_ptr<PseudoModelFilter> make_pseudo_model_filter(const Model& offset,
                                                            const PseudoModelOptions& o);
#else
SENSORFLOW_ESTIMATION_FILTER_FACTORY std::unique_ptr<PseudoModelFilter>
make_pseudo_model_filter(const Model& offset, const PseudoModelOptions& o) {
    const SourceLocation& where = offset.where();
    for (std::size_t i = 0; i < offset.component_count(); ++i)
        if (offset.group(i) == Group::signal)
            throw ConfigError("the pseudo-model has no signal model, but component '" +
                                  offset.component(i).name() + "' is listed as a signal",
                              offset.component(i).where(),
                              "list the offset's components under `noise`; the signal is the "
                              "filter's own state (use `kalman` to model the signal)");
    if (offset.measurement_size() != 1)
        throw ConfigError("the pseudo-model reads one sensor channel; the model has " +
                              std::to_string(offset.measurement_size()),
                          where, "remove `channels` from the model");
    if (!(o.dt > 0.0) || !std::isfinite(o.dt))
        throw ConfigError("the sample period must be a finite number > 0", where);
    if (offset.state_size() > 0) {
        offset.validate(o.dt);
    } else {
        require_psd(offset.measurement_covariance(), "R (the sum of the white-noise components)",
                    where);
    }
    if (!std::isfinite(o.sensitivity) || o.sensitivity == 0.0)
        throw ConfigError("the sensitivity must be a finite number other than 0 (got " +
                              std::to_string(o.sensitivity) + ")",
                          where, "the pseudo-model divides the measurement by it");
    auto non_negative = [&](double v, const char* name) {
        if (!(v >= 0.0) || !std::isfinite(v))
            throw ConfigError(std::string(name) + " must be a finite number >= 0 (got " +
                                  std::to_string(v) + ")",
                              where);
    };
    non_negative(o.sensitivity_variance, "the sensitivity's initial variance");
    non_negative(o.sensitivity_q, "the sensitivity's random-walk density");
    non_negative(o.signal_variance_per_step, "the signal's process noise variance");
    non_negative(o.signal_q, "the signal's process noise density");
    if (!std::isfinite(o.signal_initial))
        throw ConfigError("the signal's initial value must be finite", where);
    if (o.signal_initial_variance) non_negative(*o.signal_initial_variance, "the signal's P0");
    non_negative(o.adaptive_gate, "the adaptive gate");
    non_negative(o.adaptive_signal_variance, "the adaptive signal variance");
    if (o.adaptive_gate > 0.0 && !(o.adaptive_signal_variance > o.signal_variance_per_step))
        throw ConfigError("an adaptive gate needs an adaptive signal variance larger than the "
                          "signal's process noise",
                          where,
                          "set adaptive_signal_variance, e.g. to the square of the "
                          "largest change expected in one step");
    const double r =
        o.measurement_variance ? *o.measurement_variance : offset.measurement_covariance()(0, 0);
    if (!(r > 0.0) || !std::isfinite(r))
        throw ConfigError("the pseudo-model needs a measurement noise variance R > 0 (got " +
                              std::to_string(r) + ")",
                          where,
                          "add a `white` component to the offset model or set "
                          "measurement_variance; R sets the trade-off between attenuation "
                          "and adaptation");
    return detail::make_sized_pseudo_model<2>(offset, o, r);
}
#endif

} // namespace sensorflow::estimation
