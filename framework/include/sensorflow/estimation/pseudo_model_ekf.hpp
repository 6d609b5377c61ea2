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
// Joseph form for the optimal gain). Only P's upper triangle is stored, so P is exactly
// symmetric. Sizes up to 8 states are fixed-size (fixed_sizes.hpp), with the whole filter in
// local variables during a run() call (detail::PseudoModelWork); nothing allocates per sample.
#pragma once

#include "sensorflow/errors.hpp"
#include "sensorflow/estimation/discretization_cache.hpp"
#include "sensorflow/estimation/fixed_sizes.hpp"
#include "sensorflow/estimation/model.hpp"
#include "sensorflow/estimation/output_size.hpp"
#include "sensorflow/estimation/separate_compilation.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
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
    /// Use the structured kernel where the model allows it (see "Speed" above); false: the
    /// general arithmetic for every model, which tests compare it with.
    bool structured = true;
    /// In the structured kernel, once the covariance reaches its fixed point bit for bit, keep
    /// it instead of recomputing it (identical results; false: recompute at every sample).
    bool reuse_fixed_point = true;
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
    /// The sum of the samples' NIS, in sample order, and how many samples were updated.
    virtual double nis_sum() const = 0;
    virtual std::size_t observed() const = 0;
    /// The first sample whose covariance was the recursion's fixed point, reused from then on
    /// (the structured kernel only; see run_structured), if any.
    virtual std::optional<std::size_t> covariance_fixed_point() const = 0;
    /// State names: "sensitivity", the offset model's "component.state"s, "signal".
    std::vector<std::string> state_names() const {
        std::vector<std::string> names{"sensitivity"};
        for (auto& s : offset_model().state_names()) names.push_back(s);
        names.push_back("signal");
        return names;
    }
};

namespace detail {

/// Index of P(i, j), i <= j, in the upper triangle of an n x n matrix packed row after row.
constexpr std::size_t packed_upper(std::size_t n, std::size_t i, std::size_t j) {
    return i * n - i * (i - 1) / 2 + (j - i);
}

/// k for a fixed state size N, Eigen::Dynamic otherwise.
constexpr int size_if_fixed(int n, int k) {
    return n == Eigen::Dynamic ? Eigen::Dynamic : k;
}

/// Everything one sample reads and writes: the state x = [k, o..., a], P's upper triangle
/// (packed_upper), the offset model's Phi (row after row), Q (packed), H_o, and scratch. Fixed
/// sizes use plain arrays, which run() copies into a local variable for the whole call: the
/// compiler then keeps them in registers across samples. On the filter's members it could not,
/// since an output span might alias them; and Eigen's fixed-size version of this filter stored
/// entries one by one and reloaded them as packed vectors, stalling on store forwarding (it ran
/// at about 0.8 of this layout's speed). Dynamic sizes use vectors, sized once.
template <int N>
struct PseudoModelWork {
    static constexpr bool fixed = N != Eigen::Dynamic;
    template <int K>
    using Array = std::conditional_t<K == Eigen::Dynamic, std::vector<double>,
                                     std::array<double, static_cast<std::size_t>(K < 0 ? 0 : K)>>;

    // Zero for fixed sizes; the constructor sizes the dynamic ones.
    Array<N> x{}, h{}, pht{};
    Array<size_if_fixed(N, N*(N + 1) / 2)> p{};
    Array<size_if_fixed(N, N - 1)> j{}, pj{}; // over [k, o]
    Array<size_if_fixed(N, (N - 2) * (N - 2))> phi{}, phi_p{};
    Array<size_if_fixed(N, (N - 1) * (N - 2) / 2)> q{}; // Q_o, packed
    Array<size_if_fixed(N, N - 2)> h_o{}, prev_h_o{}, ko{}, xo{};
    double q_a = 0.0, q_k = 0.0, prev_z = 0.0;
    bool have_prev_z = false;
    std::size_t samples = 0, adaptations = 0, observed = 0;
    std::optional<std::size_t> fixed_point;
    double nis_sum = 0.0;

    explicit PseudoModelWork(std::size_t n) {
        if constexpr (!fixed) {
            const std::size_t o = n - 2;
            for (auto* a : {&x, &h, &pht}) a->assign(n, 0.0);
            p.assign(n * (n + 1) / 2, 0.0);
            j.assign(n - 1, 0.0);
            pj.assign(n - 1, 0.0);
            phi.assign(o * o, 0.0);
            phi_p.assign(o * o, 0.0);
            q.assign(o * (o + 1) / 2, 0.0);
            for (auto* a : {&h_o, &prev_h_o, &ko, &xo}) a->assign(o, 0.0);
        } else {
            (void)n;
        }
    }
};

/// N: total states (Eigen::Dynamic above max_fixed_states).
template <int N>
class PseudoModelImpl final : public PseudoModelFilter {
    using Work = PseudoModelWork<N>;

public:
    PseudoModelImpl(const Model& offset, const PseudoModelOptions& options, double r)
        : model_(offset)
        , options_(options)
        , cache_(model_, options.cache_size)
        , n_(model_.state_size() + 2)
        , r_(r)
        , h_dyn_(1, static_cast<Eigen::Index>(n_ - 2))
        , known_sensitivity_(options.sensitivity_variance == 0.0 && options.sensitivity_q == 0.0)
        , initial_(n_)
        , work_(n_)
        , staged_(n_) {
        if (Work::fixed && n_ != static_cast<std::size_t>(N))
            throw std::invalid_argument("a " + std::to_string(N) +
                                        "-state pseudo-model filter got an offset model of " +
                                        std::to_string(n_ - 2) + " states");
        const std::size_t no = n_ - 2, a = n_ - 1;
        initial_.x[0] = options.sensitivity;
        p(initial_, 0, 0) = options.sensitivity_variance;
        if (no > 0) {
            const Vector mean = model_.initial_mean();
            const Matrix p0 = model_.initial_covariance(options.dt);
            for (std::size_t i = 0; i < no; ++i) {
                initial_.x[1 + i] = mean(static_cast<Eigen::Index>(i));
                for (std::size_t j = i; j < no; ++j)
                    p(initial_, 1 + i, 1 + j) =
                        p0(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
            }
        }
        initial_.x[a] = options.signal_initial;
        p(initial_, a, a) =
            options.signal_initial_variance.value_or(model_.default_initial_variance());
        load_offset_row(options.t0);
        load_transition(options.dt);
        take_offset_row(initial_);
        take_transition(initial_);
        initial_.prev_h_o = initial_.h_o;
        work_ = initial_;
        bool unit_row = no > 0 && initial_.h_o[0] == 1.0;
        for (std::size_t i = 1; i < no; ++i) unit_row = unit_row && initial_.h_o[i] == 0.0;
        structured_ = Work::fixed && options.structured && known_sensitivity_ && unit_row &&
                      !model_.time_varying_output() && options.adaptive_gate == 0.0;
    }
    PseudoModelImpl(const PseudoModelImpl&) = delete;
    PseudoModelImpl& operator=(const PseudoModelImpl&) = delete;

    std::size_t state_size() const override { return n_; }
    Vector state() const override {
        Vector x(static_cast<Eigen::Index>(n_));
        for (std::size_t i = 0; i < n_; ++i) x(static_cast<Eigen::Index>(i)) = work_.x[i];
        return x;
    }
    Matrix covariance() const override {
        Matrix full(static_cast<Eigen::Index>(n_), static_cast<Eigen::Index>(n_));
        for (std::size_t i = 0; i < n_; ++i)
            for (std::size_t j = 0; j < n_; ++j)
                full(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = sym(work_, i, j);
        return full;
    }
    std::size_t samples() const override { return work_.samples; }
    const Model& offset_model() const override { return model_; }
    double measurement_variance() const override { return r_; }
    std::size_t discretizations() const override { return cache_.computations(); }
    std::size_t adaptations() const override { return work_.adaptations; }
    double nis_sum() const override { return work_.nis_sum; }
    std::size_t observed() const override { return work_.observed; }
    std::optional<std::size_t> covariance_fixed_point() const override { return work_.fixed_point; }

    void run(std::span<const double> z, const PseudoModelOutputs& out,
             std::span<const double> timestamps) override {
        const std::size_t count = z.size();
        if (!timestamps.empty() && timestamps.size() != count)
            throw std::invalid_argument("pseudo-model got " + std::to_string(timestamps.size()) +
                                        " timestamps for " + std::to_string(count) + " samples");
        require_output_size(out.state, count, n_, "pseudo-model", "state");
        require_output_size(out.covariance, count, n_ * n_, "pseudo-model", "covariance");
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
        if constexpr (Work::fixed && N >= 3) {
            if (structured_ && timestamps.empty() && out.state.empty() && out.covariance.empty())
                return run_structured(z, out);
        }
        if (known_sensitivity_)
            run_with<true>(z, out, timestamps);
        else
            run_with<false>(z, out, timestamps);
    }

private:
    /// The state size: a constant for fixed sizes, so that every loop below has constant bounds.
    std::size_t size() const {
        if constexpr (Work::fixed) return N;
        return n_;
    }
    /// P(i, j), i <= j.
    double& p(Work& w, std::size_t i, std::size_t j) const {
        return w.p[packed_upper(size(), i, j)];
    }
    double sym(const Work& w, std::size_t i, std::size_t j) const {
        return i <= j ? w.p[packed_upper(size(), i, j)] : w.p[packed_upper(size(), j, i)];
    }
    template <bool Known>
    void run_with(std::span<const double> z, const PseudoModelOutputs& out,
                  std::span<const double> timestamps) {
        if constexpr (Work::fixed) {
            Work w = work_; // see PseudoModelWork
            try {
                run_on<Known>(w, z, out, timestamps);
            } catch (...) {
                work_ = w;
                throw;
            }
            work_ = w;
        } else {
            run_on<Known>(work_, z, out, timestamps);
        }
    }

    /// Known: the sensitivity is known and constant (no initial variance, no random walk). Its
    /// row of P is then zero at every step, exactly, and k never changes: the arithmetic skips
    /// the row, and 1/k is computed once.
    template <bool Known>
    [[gnu::always_inline]] void run_on(Work& w, std::span<const double> z,
                                       const PseudoModelOutputs& out,
                                       std::span<const double> timestamps) {
        constexpr std::size_t first = Known ? 1 : 0; // the first state the arithmetic touches
        const double inv_known_k = 1.0 / w.x[0];
        const bool time_varying = model_.time_varying_output();
        const bool needs_dt =
            model_.depends_on_dt() || options_.signal_q != 0.0 || options_.sensitivity_q != 0.0;
        constexpr double nan = std::numeric_limits<double>::quiet_NaN();
        const PseudoModelOutputs o = out; // not reloaded after each store into the outputs
        const bool want_llf = !o.log_likelihood.empty();
        const std::size_t n = size(), a = n - 1;
        for (std::size_t k = 0; k < z.size(); ++k) {
            const std::size_t sample = w.samples;
            double t = options_.t0 + static_cast<double>(sample) * options_.dt;
            if (!timestamps.empty()) {
                t = timestamps[k];
                if (!std::isfinite(t) || (have_last_t_ && !(t > last_t_)))
                    fail_timestamp(sample, t);
                if (have_last_t_ && needs_dt && load_transition(t - last_t_)) take_transition(w);
                last_t_ = t;
                have_last_t_ = true;
            }
            if (time_varying) {
                load_offset_row(t);
                take_offset_row(w);
            }
            predict<Known>(w, sample, inv_known_k);

            const double zk = z[k];
            double nis = nan, llf = 0.0, innovation = nan, s = nan;
            if (!std::isnan(zk)) {
                const double kk = w.x[0];
                double b = 0.0;
                for (std::size_t i = 0; i + 2 < n; ++i) b += w.h_o[i] * w.x[1 + i];
                innovation = zk - (kk * w.x[a] + b);
                if constexpr (!Known) w.h[0] = w.x[a];
                for (std::size_t i = 0; i + 2 < n; ++i) w.h[1 + i] = w.h_o[i];
                w.h[a] = kk;
                s = r_;
                for (std::size_t i = first; i < n; ++i) {
                    double v = 0.0;
                    for (std::size_t j = first; j < n; ++j) v += sym(w, i, j) * w.h[j];
                    w.pht[i] = v;
                    s += w.h[i] * v;
                }
                if (!(s > 0.0) || !std::isfinite(s)) fail_innovation_variance(sample, s);
                if (options_.adaptive_gate > 0.0 &&
                    innovation * innovation > options_.adaptive_gate * s &&
                    options_.adaptive_signal_variance > w.q_a) {
                    // P_aa += extra changes P H' only in its signal entry, and S by extra H_a^2.
                    const double extra = options_.adaptive_signal_variance - w.q_a;
                    p(w, a, a) += extra;
                    w.pht[a] += extra * w.h[a];
                    s += extra * w.h[a] * w.h[a];
                    ++w.adaptations;
                }
                const double inv_s = 1.0 / s, gain = innovation * inv_s;
                for (std::size_t i = first; i < n; ++i) w.x[i] += w.pht[i] * gain;
                // The Joseph form for the optimal gain, P - (P H')(P H')' / S, on the triangle.
                for (std::size_t i = first; i < n; ++i) {
                    const double scaled = w.pht[i] * inv_s;
                    for (std::size_t j = i; j < n; ++j) p(w, i, j) -= scaled * w.pht[j];
                }
                nis = innovation * gain;
                if (want_llf) llf = -0.5 * (std::log(2.0 * std::numbers::pi) + std::log(s) + nis);
                if (!Known && (!(std::abs(w.x[0]) > 0.0) || !std::isfinite(w.x[0])))
                    fail_sensitivity(sample, w.x[0]);
                w.prev_z = zk;
                w.have_prev_z = true;
                w.nis_sum += nis;
                ++w.observed;
            } else {
                w.have_prev_z = false;
            }
            if (time_varying) w.prev_h_o = w.h_o;
            ++w.samples;
            write(w, o, k, innovation, s, nis, llf);
        }
    }

    /// The structured kernel: a known constant sensitivity, an offset read through its first
    /// state alone (H_o = [1, 0, ...]: ARMA, random walk, Gauss-Markov), a uniform stream, no
    /// adaptation. The state and the upper triangle of P are local variables with the offset's
    /// size M known to the compiler, and every product with a structural zero (k's row of P,
    /// H_o's zeros, the Jacobian's zeros) is left out: what a hand-written filter for one model
    /// computes. The remaining operations are run_on()'s, in its order, but for sums that
    /// start at their first term instead of 0 (the same value but for the sign of a zero):
    /// tests find the two equal.
    ///
    /// Its covariance does not depend on the data: with k known, F and H are constant, so P
    /// follows the Riccati recursion alone, which the filter steps through until a sample's P
    /// is bit for bit the previous sample's. From there on every later P, S and gain is that
    /// one too, exactly (the same arithmetic on the same operands), until a missing sample
    /// changes the recursion: the kernel then only updates the state, with the same operations
    /// the full step would make, so the results are identical and the division and the
    /// covariance arithmetic are gone from the loop. (Unlike a steady-state approximation that
    /// freezes the gain once P changes by less than a tolerance, nothing is approximated.)
    void run_structured(std::span<const double> z, const PseudoModelOutputs& out) {
        const PseudoModelOutputs o = out; // not reloaded after each store into the outputs
        constexpr std::size_t M = static_cast<std::size_t>(N) - 2, A = M + 1;
        Work& w = work_;
        std::array<double, M> xo, poa, pht_o;
        std::array<double, M*(M + 1) / 2> poo;
        std::array<double, M * M> phi, phi_p;
        std::array<double, M*(M + 1) / 2> q;
        auto oo = [](std::size_t i, std::size_t j) { // P_oo(i, j), i <= j, packed
            return packed_upper(M, i, j);
        };
        for (std::size_t i = 0; i < M; ++i) {
            xo[i] = w.x[1 + i];
            poa[i] = p(w, 1 + i, A);
            for (std::size_t j = i; j < M; ++j) {
                poo[oo(i, j)] = p(w, 1 + i, 1 + j);
                q[oo(i, j)] = w.q[packed_upper(M, i, j)];
            }
            for (std::size_t j = 0; j < M; ++j) phi[i * M + j] = w.phi[i * M + j];
        }
        double a = w.x[A], paa = p(w, A, A);
        const double k = w.x[0], inv_k = 1.0 / w.x[0], r = r_;
        const double q_measured = w.q_a + (options_.correlation == NoiseCorrelation::ignored
                                               ? r * inv_k * inv_k
                                               : 0.0),
                     q_unmeasured = w.q_a + r * inv_k * inv_k;
        const double k_std = std::sqrt(std::max(0.0, w.p[0]));
        double prev_z = w.prev_z, nis_sum = w.nis_sum;
        bool have_prev = w.have_prev_z;
        std::size_t sample = w.samples, observed = w.observed;
        constexpr double nan = std::numeric_limits<double>::quiet_NaN();
        const bool want_llf = !o.log_likelihood.empty();
        auto symmetric = [&](std::size_t i, std::size_t j) {
            return i <= j ? poo[oo(i, j)] : poo[oo(j, i)];
        };
        // The fixed point of the recursion, once reached: the previous sample's P after its
        // update (when that sample was a full step of the same kind), and what it gives.
        std::array<double, M*(M + 1) / 2> last_poo{};
        std::array<double, M> last_poa{};
        double last_paa = 0.0, fixed_s = 0.0, fixed_inv_s = 0.0, fixed_pht_a = 0.0;
        std::array<double, M> fixed_pht_o{};
        bool last_full = false, fixed = false;
        const bool reuse = options_.reuse_fixed_point;
        std::optional<std::size_t> fixed_point = w.fixed_point;
        auto same_bits = [](double x, double y) {
            return std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y);
        };
        auto emit = [&](std::size_t n, double innovation, double s, double nis, double llf) {
            if (!o.signal.empty()) o.signal[n] = a;
            if (!o.signal_std.empty()) o.signal_std[n] = std::sqrt(std::max(0.0, paa));
            if (!o.sensitivity.empty()) o.sensitivity[n] = k;
            if (!o.sensitivity_std.empty()) o.sensitivity_std[n] = k_std;
            if (!o.offset.empty()) o.offset[n] = xo[0];
            if (!o.offset_std.empty()) o.offset_std[n] = std::sqrt(std::max(0.0, poo[oo(0, 0)]));
            if (!o.innovation.empty()) o.innovation[n] = innovation;
            if (!o.innovation_variance.empty()) o.innovation_variance[n] = s;
            if (!o.nis.empty()) o.nis[n] = nis;
            if (!o.log_likelihood.empty()) o.log_likelihood[n] = llf;
        };
        // Predicts the state (the covariance is the caller's); false when the signal's
        // prediction is not finite.
        auto predict_state = [&] {
            const double a_next = have_prev ? (prev_z - xo[0]) * inv_k : a;
            std::array<double, M> next;
            for (std::size_t i = 0; i < M; ++i) {
                double v = phi[i * M] * xo[0];
                for (std::size_t j = 1; j < M; ++j) v += phi[i * M + j] * xo[j];
                next[i] = v;
            }
            xo = next;
            a = a_next;
            return std::isfinite(a_next);
        };
        // No try block: a handler would take the locals' addresses and keep them out of
        // registers. A failure leaves the filter as it was before this call.
        for (std::size_t n = 0; n < z.size(); ++n, ++sample) {
            const double zk = z[n];
            if (reuse && fixed && have_prev &&
                !std::isnan(zk)) { // P, S and the gain are the fixed point's
                if (!predict_state()) fail_signal_prediction(sample);
                const double innovation = zk - (k * a + xo[0]);
                const double gain = innovation * fixed_inv_s;
                for (std::size_t i = 0; i < M; ++i) xo[i] += fixed_pht_o[i] * gain;
                a += fixed_pht_a * gain;
                const double nis = innovation * gain;
                const double llf =
                    want_llf ? -0.5 * (std::log(2.0 * std::numbers::pi) + std::log(fixed_s) + nis)
                             : 0.0;
                prev_z = zk;
                nis_sum += nis;
                ++observed;
                emit(n, innovation, fixed_s, nis, llf);
                continue;
            }
            fixed = false;
            const bool full = have_prev && !std::isnan(zk); // the recursion's usual step

            // Predict (run_on's predict() with J = [-1/k, 0, ...] or 0).
            for (std::size_t i = 0; i < M; ++i)
                for (std::size_t j = 0; j < M; ++j) {
                    double t = phi[i * M] * symmetric(0, j);
                    for (std::size_t l = 1; l < M; ++l) t += phi[i * M + l] * symmetric(l, j);
                    phi_p[i * M + j] = t;
                }
            double new_aa;
            std::array<double, M> pj; // P_oo J_o' + f_aa P_oa
            if (have_prev) {
                new_aa = q_measured + -inv_k * (poo[oo(0, 0)] * -inv_k);
                for (std::size_t i = 0; i < M; ++i) pj[i] = symmetric(i, 0) * -inv_k;
            } else {
                new_aa = paa + q_unmeasured;
                pj = poa;
            }
            for (std::size_t i = 0; i < M; ++i) { // P_oa' = Phi pj
                double v = phi[i * M] * pj[0];
                for (std::size_t j = 1; j < M; ++j) v += phi[i * M + j] * pj[j];
                poa[i] = v;
            }
            if (!predict_state()) fail_signal_prediction(sample);
            for (std::size_t i = 0; i < M; ++i)
                for (std::size_t j = i; j < M; ++j) {
                    double v = q[oo(i, j)];
                    for (std::size_t l = 0; l < M; ++l) v += phi_p[i * M + l] * phi[j * M + l];
                    poo[oo(i, j)] = v;
                }
            paa = new_aa;

            // Update with H = [1, 0, ..., k] on [o, a].
            double nis = nan, llf = 0.0, innovation = nan, s = nan;
            if (!std::isnan(zk)) {
                innovation = zk - (k * a + xo[0]);
                for (std::size_t i = 0; i < M; ++i) pht_o[i] = symmetric(i, 0) + poa[i] * k;
                const double pht_a = poa[0] + paa * k;
                s = (r + pht_o[0]) + k * pht_a;
                if (!(s > 0.0) || !std::isfinite(s)) fail_innovation_variance(sample, s);
                const double inv_s = 1.0 / s, gain = innovation * inv_s;
                for (std::size_t i = 0; i < M; ++i) xo[i] += pht_o[i] * gain;
                a += pht_a * gain;
                for (std::size_t i = 0; i < M; ++i) {
                    const double scaled = pht_o[i] * inv_s;
                    for (std::size_t j = i; j < M; ++j) poo[oo(i, j)] -= scaled * pht_o[j];
                    poa[i] -= scaled * pht_a;
                }
                paa -= pht_a * inv_s * pht_a;
                nis = innovation * gain;
                if (want_llf) llf = -0.5 * (std::log(2.0 * std::numbers::pi) + std::log(s) + nis);
                prev_z = zk;
                have_prev = true;
                nis_sum += nis;
                ++observed;
                if (full) {
                    fixed = last_full && same_bits(paa, last_paa);
                    for (std::size_t i = 0; i < M; ++i) {
                        fixed = fixed && same_bits(poa[i], last_poa[i]);
                        for (std::size_t j = i; j < M; ++j)
                            fixed = fixed && same_bits(poo[oo(i, j)], last_poo[oo(i, j)]);
                    }
                    if (fixed && !fixed_point) fixed_point = sample + 1;
                    last_poo = poo;
                    last_poa = poa;
                    last_paa = paa;
                    fixed_s = s;
                    fixed_inv_s = inv_s;
                    fixed_pht_o = pht_o;
                    fixed_pht_a = pht_a;
                }
            } else {
                have_prev = false;
            }
            last_full = full;
            emit(n, innovation, s, nis, llf);
        }
        store(xo, poa, poo, a, paa, prev_z, have_prev, sample, observed, nis_sum);
        if (reuse) w.fixed_point = fixed_point;
    }
    template <std::size_t M>
    void store(const std::array<double, M>& xo, const std::array<double, M>& poa,
               const std::array<double, M*(M + 1) / 2>& poo, double a, double paa, double prev_z,
               bool have_prev, std::size_t samples, std::size_t observed, double nis_sum) {
        Work& w = work_;
        const std::size_t A = M + 1;
        for (std::size_t i = 0; i < M; ++i) {
            w.x[1 + i] = xo[i];
            p(w, 1 + i, A) = poa[i];
            for (std::size_t j = i; j < M; ++j) p(w, 1 + i, 1 + j) = poo[packed_upper(M, i, j)];
        }
        w.x[A] = a;
        p(w, A, A) = paa;
        w.prev_z = prev_z;
        w.have_prev_z = have_prev;
        w.samples = samples;
        w.observed = observed;
        w.nis_sum = nis_sum;
    }

    // The loaders write into staged_, never into the run's Work: a call that took the Work's
    // address would keep it out of registers for the whole run. take_*() copy, inlined.

    /// Stages Phi_o, Q_o and the process noises of k and a for the step dt (from the cache);
    /// false when dt is the step staged last.
    bool load_transition(double dt) {
        if (std::abs(dt - loaded_dt_) <= DiscretizationCache::same_period * dt) return false;
        Work& w = staged_;
        const std::size_t no = n_ - 2;
        if (no > 0) {
            const DiscretizationCache::Entry& e = cache_.get(dt);
            for (std::size_t i = 0; i < no; ++i)
                for (std::size_t j = 0; j < no; ++j) {
                    const auto r = static_cast<Eigen::Index>(i), c = static_cast<Eigen::Index>(j);
                    w.phi[i * no + j] = e.phi(r, c);
                    if (j >= i) w.q[packed_upper(no, i, j)] = e.q(r, c);
                }
        }
        w.q_k = options_.sensitivity_q * dt;
        w.q_a = options_.signal_variance_per_step + options_.signal_q * dt;
        loaded_dt_ = dt;
        return true;
    }
    [[gnu::always_inline]] void take_transition(Work& w) const {
        w.phi = staged_.phi;
        w.q = staged_.q;
        w.q_k = staged_.q_k;
        w.q_a = staged_.q_a;
    }

    /// Stages H_o at time t.
    void load_offset_row(double t) {
        const std::size_t no = n_ - 2;
        if (no == 0) return;
        model_.measurement_matrix(t, h_dyn_);
        for (std::size_t i = 0; i < no; ++i)
            staged_.h_o[i] = h_dyn_(0, static_cast<Eigen::Index>(i));
    }
    [[gnu::always_inline]] void take_offset_row(Work& w) const { w.h_o = staged_.h_o; }

    // F = [1 0 0; 0 Phi_o 0; J f_aa]: the [k, o] block is block-diagonal and the signal row is J
    // (with f_aa = 0, except on the random-walk fallback). P^- = F P F' + Q, block by block.
    template <bool Known>
    [[gnu::always_inline]] void predict(Work& w, std::size_t sample, double inv_known_k) const {
        constexpr std::size_t first = Known ? 1 : 0;
        const std::size_t n = size(), no = n - 2, ns = n - 1, a = n - 1;
        // One division (they dominate a step's cost), or none.
        const double inv_k = Known ? inv_known_k : 1.0 / w.x[0];
        double a_next = w.x[a], f_aa = 1.0, q_aa = w.q_a;
        if (w.have_prev_z) {
            double b = 0.0;
            for (std::size_t i = 0; i < no; ++i) b += w.prev_h_o[i] * w.x[1 + i];
            a_next = (w.prev_z - b) * inv_k;
            w.j[0] = -a_next * inv_k;
            for (std::size_t i = 0; i < no; ++i) w.j[1 + i] = -w.prev_h_o[i] * inv_k;
            f_aa = 0.0;
            if (options_.correlation == NoiseCorrelation::ignored) q_aa += r_ * inv_k * inv_k;
        } else {
            for (std::size_t i = 0; i < ns; ++i) w.j[i] = 0.0;
            q_aa += r_ * inv_k * inv_k;
        }
        if (!std::isfinite(a_next)) fail_signal_prediction(sample);

        // pj = P_ss J' + f_aa P_sa; P_aa' = J P_ss J' + 2 f_aa J P_sa + f_aa^2 P_aa + q_aa.
        double new_aa = f_aa * f_aa * p(w, a, a) + q_aa;
        for (std::size_t i = first; i < ns; ++i) {
            double v = 0.0;
            for (std::size_t j = first; j < ns; ++j) v += sym(w, i, j) * w.j[j];
            new_aa += w.j[i] * (v + 2.0 * f_aa * p(w, i, a));
            w.pj[i] = v + f_aa * p(w, i, a);
        }
        // P_sa' = F_ss pj; P_ko' = P_ko Phi_o'; P_oo' = Phi_o P_oo Phi_o' + Q_o.
        if constexpr (!Known) p(w, 0, a) = w.pj[0];
        for (std::size_t i = 0; i < no; ++i) {
            double v = 0.0, ko = 0.0;
            for (std::size_t j = 0; j < no; ++j) {
                v += w.phi[i * no + j] * w.pj[1 + j];
                if constexpr (!Known) ko += p(w, 0, 1 + j) * w.phi[i * no + j];
            }
            p(w, 1 + i, a) = v;
            w.ko[i] = ko;
            for (std::size_t j = 0; j < no; ++j) {
                double t = 0.0;
                for (std::size_t l = 0; l < no; ++l) t += w.phi[i * no + l] * sym(w, 1 + l, 1 + j);
                w.phi_p[i * no + j] = t;
            }
        }
        for (std::size_t i = 0; i < no; ++i) {
            if constexpr (!Known) p(w, 0, 1 + i) = w.ko[i];
            for (std::size_t j = i; j < no; ++j) {
                double v = w.q[packed_upper(no, i, j)];
                for (std::size_t l = 0; l < no; ++l) v += w.phi_p[i * no + l] * w.phi[j * no + l];
                p(w, 1 + i, 1 + j) = v;
            }
        }
        if constexpr (!Known) p(w, 0, 0) += w.q_k;
        p(w, a, a) = new_aa;

        for (std::size_t i = 0; i < no; ++i) {
            double v = 0.0;
            for (std::size_t j = 0; j < no; ++j) v += w.phi[i * no + j] * w.x[1 + j];
            w.xo[i] = v;
        }
        for (std::size_t i = 0; i < no; ++i) w.x[1 + i] = w.xo[i];
        w.x[a] = a_next;
    }

    [[gnu::always_inline]] void write(const Work& w, const PseudoModelOutputs& out, std::size_t k,
                                      double innovation, double s, double nis, double llf) const {
        const std::size_t n = size(), no = n - 2, a = n - 1;
        if (!out.state.empty())
            for (std::size_t i = 0; i < n; ++i) out.state[k * n + i] = w.x[i];
        if (!out.covariance.empty())
            for (std::size_t i = 0; i < n; ++i)
                for (std::size_t j = 0; j < n; ++j)
                    out.covariance[(k * n + i) * n + j] = sym(w, i, j);
        if (!out.signal.empty()) out.signal[k] = w.x[a];
        if (!out.signal_std.empty()) out.signal_std[k] = std::sqrt(std::max(0.0, sym(w, a, a)));
        if (!out.sensitivity.empty()) out.sensitivity[k] = w.x[0];
        if (!out.sensitivity_std.empty())
            out.sensitivity_std[k] = std::sqrt(std::max(0.0, sym(w, 0, 0)));
        if (!out.offset.empty()) {
            double b = 0.0;
            for (std::size_t i = 0; i < no; ++i) b += w.h_o[i] * w.x[1 + i];
            out.offset[k] = b;
        }
        if (!out.offset_std.empty()) {
            double var = 0.0;
            for (std::size_t i = 0; i < no; ++i)
                for (std::size_t j = 0; j < no; ++j)
                    var += w.h_o[i] * sym(w, 1 + i, 1 + j) * w.h_o[j];
            out.offset_std[k] = std::sqrt(std::max(0.0, var));
        }
        if (!out.innovation.empty()) out.innovation[k] = innovation;
        if (!out.innovation_variance.empty()) out.innovation_variance[k] = s;
        if (!out.nis.empty()) out.nis[k] = nis;
        if (!out.log_likelihood.empty()) out.log_likelihood[k] = llf;
    }

    // The failures, out of the sample loop's way.
    [[noreturn, gnu::noinline, gnu::cold]] void fail_timestamp(std::size_t sample, double t) const {
        throw DataError("sample " + std::to_string(sample) + ": timestamp " + std::to_string(t) +
                        " does not follow " + std::to_string(last_t_) +
                        " (timestamps must be finite and increasing)");
    }
    [[noreturn, gnu::noinline, gnu::cold]] static void fail_innovation_variance(std::size_t sample,
                                                                                double s) {
        throw ProcessingError("sample " + std::to_string(sample) +
                              ": the pseudo-model's innovation variance is " + std::to_string(s) +
                              " (the filter diverged)");
    }
    [[noreturn, gnu::noinline, gnu::cold]] static void fail_sensitivity(std::size_t sample,
                                                                        double k) {
        throw ProcessingError("sample " + std::to_string(sample) +
                              ": the sensitivity estimate reached " + std::to_string(k) +
                              "; the pseudo-model divides by it");
    }
    [[noreturn, gnu::noinline, gnu::cold]] static void fail_signal_prediction(std::size_t sample) {
        throw ProcessingError("sample " + std::to_string(sample) +
                              ": the pseudo-model's signal prediction is not finite");
    }

    Model model_;
    PseudoModelOptions options_;
    DiscretizationCache cache_;
    std::size_t n_;
    double r_;
    Matrix h_dyn_;
    bool known_sensitivity_;
    bool structured_ = false; ///< run_structured() applies (set once, so chunks agree)
    Work initial_, work_, staged_;
    double loaded_dt_ = std::numeric_limits<double>::quiet_NaN();
    double last_t_ = 0.0;
    bool have_last_t_ = false;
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
/// above (fixed_sizes.hpp; where it is compiled: separate_compilation.hpp).
#if defined(SENSORFLOW_ESTIMATION_COMPILED_ELSEWHERE) &&                                           \
    !defined(SENSORFLOW_ESTIMATION_DEFINE_PSEUDO_MODEL_FACTORY)
std::unique_ptr<PseudoModelFilter> make_pseudo_model_filter(const Model& offset,
                                                            const PseudoModelOptions& o);
#else
SENSORFLOW_ESTIMATION_INLINE std::unique_ptr<PseudoModelFilter>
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
