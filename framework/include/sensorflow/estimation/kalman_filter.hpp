// The linear Kalman filter over a Model, behind a type-erased interface that processes a whole span
// of samples per virtual call. make_filter() picks a fixed-size instantiation for 1..8 states
// (chosen at configuration time; see fixed_sizes.hpp) and a dynamic-size one above, each with a
// scalar-measurement variant for one-channel models.
//
//     auto filter = make_filter(model, {.dt = 0.01});
//     filter->run(z, {.state = x_out, .nis = nis_out});
#pragma once

#include "sensorflow/estimation/discretization_cache.hpp"
#include "sensorflow/estimation/fixed_sizes.hpp"
#include "sensorflow/estimation/kalman_core.hpp"
#include "sensorflow/estimation/model.hpp"
#include "sensorflow/estimation/output_size.hpp"
#include "sensorflow/estimation/separate_compilation.hpp"

#include <memory>
#include <optional>
#include <span>
#include <stdexcept>

namespace sensorflow::estimation {

struct FilterOptions {
    double dt =
        1.0; ///< sample period (s) of a regular stream, and of the step into the first sample
    double t0 = 0.0;            ///< time (s) of the first sample of a regular stream
    std::optional<Vector> x0{}; ///< overrides the model's initial mean (x0|0)
    std::optional<Matrix> p0{}; ///< overrides the model's initial covariance (P0|0)
    std::size_t cache_size = 4; ///< distinct sample periods kept discretized (irregular streams)
};

/// Where run() writes its per-sample results; an empty span is not written. Sizes per sample:
/// n = state size, m = measurement size. Matrices are stored row after row.
struct FilterOutputs {
    std::span<double> state{};                ///< n: x_k|k
    std::span<double> state_std{};            ///< n: sqrt(diag P_k|k)
    std::span<double> covariance{};           ///< n*n: P_k|k
    std::span<double> predicted_state{};      ///< n: x_k|k-1
    std::span<double> predicted_covariance{}; ///< n*n: P_k|k-1
    std::span<double> innovation{};           ///< m: z - H x_k|k-1 (NaN where z is missing)
    std::span<double> innovation_variance{};  ///< m: diag S (NaN where z is missing)
    std::span<double> nis{};                  ///< 1: v' S^-1 v (NaN when nothing was observed)
    std::span<double> log_likelihood{};       ///< 1: statsmodels' llf_obs (0 when nothing observed)
    std::span<double> signal{};               ///< m: H_signal x_k|k, the signal components' sum
    std::span<double> signal_std{};           ///< m: its standard deviation
};

class Filter {
public:
    virtual ~Filter() = default;
    virtual std::size_t state_size() const = 0;
    virtual std::size_t measurement_size() const = 0;
    /// Filters z (m values per sample, sample after sample; NaN = missing). `timestamps` (s, one
    /// per sample, increasing) are for irregular streams; empty means t = t0 + k dt.
    virtual void run(std::span<const double> z, const FilterOutputs& out = {},
                     std::span<const double> timestamps = {}) = 0;
    virtual Vector state() const = 0;
    virtual Matrix covariance() const = 0;
    virtual void set_state(const Vector& x, const Matrix& p) = 0;
    /// Samples processed since construction or reset().
    virtual std::size_t samples() const = 0;
    virtual void reset() = 0;
    virtual const Model& model() const = 0;
    /// How many times the model was discretized (1 for a regular stream).
    virtual std::size_t discretizations() const = 0;
    /// Samples observed, NIS and log-likelihood summed since construction or reset(), whatever
    /// outputs run() was given.
    virtual FilterTotals totals() const = 0;
};

namespace detail {

/// N: states (Eigen::Dynamic above max_fixed_states); M: measurements, 1 or Eigen::Dynamic.
/// make_filter() picks M = 1 for a one-channel model: its update divides by the scalar S instead of
/// factoring it.
template <int N, int M = Eigen::Dynamic>
class KalmanFilterImpl final : public Filter {
    using Core = KalmanCore<N, M>;

public:
    KalmanFilterImpl(const Model& model, const FilterOptions& options)
        : model_(model)
        , options_(options)
        , cache_(model_, options.cache_size)
        , core_(static_cast<Eigen::Index>(model_.state_size()),
                static_cast<Eigen::Index>(model_.measurement_size()))
        , signal_h_(static_cast<Eigen::Index>(model_.measurement_size()),
                    static_cast<Eigen::Index>(model_.state_size()))
        , signal_hp_(signal_h_.rows(), signal_h_.cols()) {
        const auto n = static_cast<Eigen::Index>(model_.state_size());
        x0_ = options.x0 ? *options.x0 : model_.initial_mean();
        p0_ = options.p0 ? *options.p0 : model_.initial_covariance(options.dt);
        if (x0_.size() != n)
            throw ConfigError("x0 has " + std::to_string(x0_.size()) + " entries, the model has " +
                                  std::to_string(n) + " states",
                              model_.where());
        if (p0_.rows() != n || p0_.cols() != n)
            throw ConfigError("P0 must be " + std::to_string(n) + "x" + std::to_string(n),
                              model_.where());
        require_psd(p0_, "P0 (the initial covariance)", model_.where());
        core_.r() = model_.measurement_covariance();
        model_.measurement_matrix(options.t0, core_.h());
        model_.signal_matrix(options.t0, signal_h_);
        load_transition(options.dt);
        reset();
    }

    // The cache points into model_: copying would leave it pointing at the source.
    KalmanFilterImpl(const KalmanFilterImpl&) = delete;
    KalmanFilterImpl& operator=(const KalmanFilterImpl&) = delete;

    std::size_t state_size() const override { return model_.state_size(); }
    std::size_t measurement_size() const override { return model_.measurement_size(); }
    Vector state() const override { return core_.x(); }
    Matrix covariance() const override { return core_.p(); }
    void set_state(const Vector& x, const Matrix& p) override {
        if (x.size() != core_.x().size() || p.rows() != core_.p().rows() ||
            p.cols() != core_.p().cols())
            throw std::invalid_argument("set_state: wrong sizes");
        core_.x() = x;
        core_.p() = p;
    }
    std::size_t samples() const override { return samples_; }
    void reset() override {
        core_.x() = x0_;
        core_.p() = p0_;
        samples_ = 0;
        have_last_t_ = false;
        core_.reset_totals();
    }
    const Model& model() const override { return model_; }
    FilterTotals totals() const override { return core_.totals(); }
    std::size_t discretizations() const override { return cache_.computations(); }

    void run(std::span<const double> z, const FilterOutputs& out,
             std::span<const double> timestamps) override {
        const std::size_t m = M == 1 ? 1 : measurement_size(), n = state_size();
        if (z.size() % m != 0)
            throw std::invalid_argument("filter input holds " + std::to_string(z.size()) +
                                        " values, not a multiple of the " + std::to_string(m) +
                                        " measurements");
        const std::size_t count = z.size() / m;
        if (!timestamps.empty() && timestamps.size() != count)
            throw std::invalid_argument("filter got " + std::to_string(timestamps.size()) +
                                        " timestamps for " + std::to_string(count) + " samples");
        auto check_output = [count](std::span<double> s, std::size_t per, const char* name) {
            require_output_size(s, count, per, "filter", name);
        };
        check_output(out.state, n, "state");
        check_output(out.state_std, n, "state_std");
        check_output(out.covariance, n * n, "covariance");
        check_output(out.predicted_state, n, "predicted_state");
        check_output(out.predicted_covariance, n * n, "predicted_covariance");
        check_output(out.innovation, m, "innovation");
        check_output(out.innovation_variance, m, "innovation_variance");
        check_output(out.nis, 1, "nis");
        check_output(out.log_likelihood, 1, "log_likelihood");
        check_output(out.signal, m, "signal");
        check_output(out.signal_std, m, "signal_std");

        const bool log_likelihood = !out.log_likelihood.empty();
        const bool time_varying = model_.time_varying_output();
        const bool needs_dt = model_.depends_on_dt();
        constexpr double nan = std::numeric_limits<double>::quiet_NaN();
        for (std::size_t k = 0; k < count; ++k) {
            const std::size_t sample = samples_;
            double t = options_.t0 + static_cast<double>(sample) * options_.dt;
            if (!timestamps.empty()) {
                t = timestamps[k];
                if (!std::isfinite(t) || (have_last_t_ && !(t > last_t_)))
                    throw DataError("sample " + std::to_string(sample) + ": timestamp " +
                                    std::to_string(t) + " does not follow " +
                                    std::to_string(last_t_) +
                                    " (timestamps must be finite and increasing)");
                if (needs_dt) load_transition(have_last_t_ ? t - last_t_ : options_.dt);
                last_t_ = t;
                have_last_t_ = true;
            }
            if (time_varying) {
                model_.measurement_matrix(t, core_.h());
                model_.signal_matrix(t, signal_h_);
            }
            core_.predict();
            if (!out.predicted_state.empty())
                for (std::size_t i = 0; i < n; ++i)
                    out.predicted_state[k * n + i] = core_.x()(static_cast<Eigen::Index>(i));
            if (!out.predicted_covariance.empty()) write_matrix(out.predicted_covariance, k);

            const UpdateResult r = core_.update(z.data() + k * m, sample, log_likelihood);
            ++samples_;

            for (std::size_t i = 0; i < n; ++i) {
                const auto ii = static_cast<Eigen::Index>(i);
                if (!out.state.empty()) out.state[k * n + i] = core_.x()(ii);
                if (!out.state_std.empty()) out.state_std[k * n + i] = std::sqrt(core_.p()(ii, ii));
            }
            if (!out.covariance.empty()) write_matrix(out.covariance, k);
            for (std::size_t i = 0; i < m; ++i) {
                const auto ii = static_cast<Eigen::Index>(i);
                const bool seen = !std::isnan(z[k * m + i]);
                if (!out.innovation.empty())
                    out.innovation[k * m + i] = seen ? core_.innovation()(ii) : nan;
                if (!out.innovation_variance.empty())
                    out.innovation_variance[k * m + i] =
                        seen ? core_.innovation_covariance()(ii, ii) : nan;
            }
            if (!out.nis.empty()) out.nis[k] = r.nis;
            if (!out.log_likelihood.empty()) out.log_likelihood[k] = r.log_likelihood;
            if (!out.signal.empty() || !out.signal_std.empty()) {
                if (!out.signal_std.empty()) signal_hp_.noalias() = signal_h_ * core_.p();
                for (std::size_t i = 0; i < m; ++i) {
                    const auto ii = static_cast<Eigen::Index>(i);
                    if (!out.signal.empty())
                        out.signal[k * m + i] = signal_h_.row(ii).dot(core_.x());
                    if (!out.signal_std.empty())
                        out.signal_std[k * m + i] =
                            std::sqrt(std::max(0.0, signal_hp_.row(ii).dot(signal_h_.row(ii))));
                }
            }
        }
    }

private:
    void load_transition(double dt) {
        if (std::abs(dt - loaded_dt_) <= DiscretizationCache::same_period * dt) return;
        const DiscretizationCache::Entry& e = cache_.get(dt);
        core_.phi() = e.phi;
        core_.q() = e.q;
        loaded_dt_ = dt;
    }
    void write_matrix(std::span<double> dst, std::size_t k) const {
        const auto n = core_.p().rows();
        double* p = dst.data() + k * static_cast<std::size_t>(n * n);
        for (Eigen::Index i = 0; i < n; ++i)
            for (Eigen::Index j = 0; j < n; ++j) *p++ = core_.p()(i, j);
    }

    Model model_;
    FilterOptions options_;
    DiscretizationCache cache_;
    Core core_;
    typename Core::ObservationMatrix signal_h_, signal_hp_;
    Vector x0_;
    Matrix p0_;
    double loaded_dt_ = std::numeric_limits<double>::quiet_NaN();
    std::size_t samples_ = 0;
    double last_t_ = 0.0;
    bool have_last_t_ = false;
};

template <int N>
std::unique_ptr<Filter> make_measured_filter(const Model& model, const FilterOptions& options) {
    if (model.measurement_size() == 1)
        return std::make_unique<KalmanFilterImpl<N, 1>>(model, options);
    return std::make_unique<KalmanFilterImpl<N>>(model, options);
}

template <int N>
std::unique_ptr<Filter> make_sized_filter(const Model& model, const FilterOptions& options) {
    if constexpr (N > max_fixed_states) {
        return make_measured_filter<Eigen::Dynamic>(model, options);
    } else {
        if (model.state_size() == static_cast<std::size_t>(N))
            return make_measured_filter<N>(model, options);
        return make_sized_filter<N + 1>(model, options);
    }
}

} // namespace detail

/// Validates the model at period options.dt (ConfigError naming the offending matrix) and builds
/// the filter: fixed-size for 1..max_fixed_states states, dynamic above (fixed_sizes.hpp; where it
/// is compiled: separate_compilation.hpp).
#if defined(SENSORFLOW_ESTIMATION_COMPILED_ELSEWHERE) &&                                           \
    !defined(SENSORFLOW_ESTIMATION_DEFINE_FILTER_FACTORY)
std::unique_ptr<Filter> make_filter(const Model& model, const FilterOptions& options = {});
#else
SENSORFLOW_ESTIMATION_INLINE std::unique_ptr<Filter>
make_filter(const Model& model, const FilterOptions& options = {}) {
    model.validate(options.dt);
    return detail::make_sized_filter<1>(model, options);
}
#endif

} // namespace sensorflow::estimation
