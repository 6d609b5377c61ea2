#include "sensorflow/identification/allan_noise_bootstrap.hpp"

#include "sensorflow/errors.hpp"
#include "sensorflow/identification/nnls.hpp"
#include "sensorflow/identification/streaming_allan.hpp"

#include <boost/math/constants/constants.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <optional>
#include <random>
#include <thread>

namespace sensorflow::identification {

double& quantity(NoiseTermValues& v, FitQuantity q) {
    switch (q) {
    case FitQuantity::quantization:
        return v.quantization;
    case FitQuantity::angle_random_walk:
        return v.angle_random_walk;
    case FitQuantity::bias_instability:
        return v.bias_instability;
    case FitQuantity::rate_random_walk:
        return v.rate_random_walk;
    case FitQuantity::rate_ramp:
        return v.rate_ramp;
    case FitQuantity::gauss_markov_sigma:
        return v.gauss_markov_sigma;
    case FitQuantity::gauss_markov_correlation_time:
        return v.gauss_markov_correlation_s;
    }
    return v.quantization;
}

double quantity(const NoiseTermValues& v, FitQuantity q) {
    return quantity(const_cast<NoiseTermValues&>(v), q);
}

const char* quantity_key(FitQuantity q) {
    switch (q) {
    case FitQuantity::quantization:
        return "quantization";
    case FitQuantity::angle_random_walk:
        return "angle_random_walk";
    case FitQuantity::bias_instability:
        return "bias_instability";
    case FitQuantity::rate_random_walk:
        return "rate_random_walk";
    case FitQuantity::rate_ramp:
        return "rate_ramp";
    case FitQuantity::gauss_markov_sigma:
        return "gauss_markov_sigma";
    case FitQuantity::gauss_markov_correlation_time:
        return "gauss_markov_tau_s";
    }
    return "quantity";
}

const char* determination_name(Determination d) {
    switch (d) {
    case Determination::determined:
        return "determined";
    case Determination::weak:
        return "weakly determined";
    case Determination::unidentified:
        return "not identifiable from this curve";
    case Determination::at_bound:
        return "at a bound";
    case Determination::not_fitted:
        return "not fitted";
    }
    return "?";
}

FlickerStandIn flicker_stand_in(double bias_instability, const AllanCurve& curve) {
    FlickerStandIn s;
    if (!(bias_instability > 0.0) || curve.points.empty()) return s;
    const double lo = std::log10(curve.points.front().tau_s / 10.0);
    const double hi = std::log10(curve.points.back().tau_s * 10.0);
    for (double e = lo; e <= hi + 1e-9; e += 0.5)
        s.correlation_times_s.push_back(std::pow(10.0, e));
    const double level = 2.0 * boost::math::constants::ln_two<double>() /
                         boost::math::constants::pi<double>() * bias_instability * bias_instability;
    const auto rows = static_cast<Eigen::Index>(curve.points.size());
    const auto cols = static_cast<Eigen::Index>(s.correlation_times_s.size());
    Eigen::MatrixXd design(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i)
        for (Eigen::Index j = 0; j < cols; ++j)
            design(i, j) =
                gauss_markov_allan_variance(1.0, s.correlation_times_s[static_cast<std::size_t>(j)],
                                            curve.points[static_cast<std::size_t>(i)].tau_s);
    const NnlsResult r = nnls(design, Eigen::VectorXd::Constant(rows, level));
    for (Eigen::Index j = 0; j < cols; ++j) s.variances.push_back(r.solution(j));
    return s;
}

namespace {

// One Gauss-Markov component: b_{k+1} = phi b_k + w_k from its stationary distribution.
struct GaussMarkov {
    double phi = 0.0, step_sd = 0.0, state = 0.0;
};

class ReplicaDrawer {
public:
    ReplicaDrawer(const NoiseTermValues& v, const FlickerStandIn& flicker, double rate_hz,
                  std::uint64_t seed)
        : rng_(seed)
        , dt_(1.0 / rate_hz) {
        white_sd_ = v.angle_random_walk * std::sqrt(rate_hz);
        quantization_sd_ = v.quantization;
        walk_sd_ = v.rate_random_walk * std::sqrt(dt_);
        ramp_step_ = v.rate_ramp * dt_;
        auto add_gm = [&](double variance, double t) {
            if (!(variance > 0.0) || !(t > 0.0)) return;
            GaussMarkov g;
            g.phi = std::exp(-dt_ / t);
            g.step_sd = std::sqrt(variance * -std::expm1(-2.0 * dt_ / t));
            g.state = std::sqrt(variance) * normal_(rng_);
            markov_.push_back(g);
        };
        add_gm(v.gauss_markov_sigma * v.gauss_markov_sigma, v.gauss_markov_correlation_s);
        for (std::size_t j = 0; j < flicker.variances.size(); ++j)
            add_gm(flicker.variances[j], flicker.correlation_times_s[j]);
        previous_angle_ = quantization_sd_ * normal_(rng_);
    }

    void draw(std::span<double> out) {
        for (double& y : out) {
            double v = ramp_ + walk_;
            ramp_ += ramp_step_;
            if (white_sd_ > 0.0) v += white_sd_ * normal_(rng_);
            if (quantization_sd_ > 0.0) {
                const double angle = quantization_sd_ * normal_(rng_);
                v += (angle - previous_angle_) / dt_;
                previous_angle_ = angle;
            }
            for (GaussMarkov& g : markov_) {
                v += g.state;
                g.state = g.phi * g.state + g.step_sd * normal_(rng_);
            }
            if (walk_sd_ > 0.0) walk_ += walk_sd_ * normal_(rng_);
            y = v;
        }
    }

private:
    std::mt19937_64 rng_;
    std::normal_distribution<double> normal_;
    double dt_, white_sd_ = 0.0, quantization_sd_ = 0.0, walk_sd_ = 0.0, ramp_step_ = 0.0;
    double ramp_ = 0.0, walk_ = 0.0, previous_angle_ = 0.0;
    std::vector<GaussMarkov> markov_;
};

std::optional<NoiseTermValues> fit_replica(const AllanCurve& curve, const NoiseFitOptions& options,
                                           const NoiseTermValues& truth,
                                           const FlickerStandIn& flicker, std::uint64_t seed) {
    std::vector<std::size_t> sizes;
    for (const AllanPoint& p : curve.points) sizes.push_back(p.m);
    StreamingAllan allan(sizes, false, false);
    ReplicaDrawer drawer(truth, flicker, curve.sample_rate_hz, seed);
    std::vector<double> chunk(StreamingAllan::block);
    for (std::size_t done = 0; done < curve.sample_count;) {
        const std::size_t n = std::min(chunk.size(), curve.sample_count - done);
        drawer.draw(std::span<double>(chunk).first(n));
        allan.push(std::span<const double>(chunk).first(n));
        done += n;
    }
    try {
        const AllanCurve replica =
            curve_from_sums(allan, AllanKind::overlapping, curve.sample_rate_hz, curve.confidence,
                            sizes.empty() ? 0 : sizes.back());
        if (replica.points.size() != curve.points.size()) return std::nullopt;
        return fit_allan_noise(replica, options).values;
    } catch (const Error&) {
        return std::nullopt; // counted as failed
    }
}

bool fitted(const NoiseFitOptions& o, FitQuantity q) {
    switch (q) {
    case FitQuantity::quantization:
        return o.quantization;
    case FitQuantity::angle_random_walk:
        return o.angle_random_walk;
    case FitQuantity::bias_instability:
        return o.bias_instability;
    case FitQuantity::rate_random_walk:
        return o.rate_random_walk;
    case FitQuantity::rate_ramp:
        return o.rate_ramp;
    case FitQuantity::gauss_markov_sigma:
    case FitQuantity::gauss_markov_correlation_time:
        return o.gauss_markov;
    }
    return false;
}

} // namespace

bool at_bound(const AllanCurve& curve, const NoiseFitOptions& options, const NoiseFitResult& fit,
              FitQuantity q) {
    if (!fitted(options, q)) return false;
    if (!(quantity(fit.values, q) > 0.0)) return true;
    if (q != FitQuantity::gauss_markov_sigma && q != FitQuantity::gauss_markov_correlation_time)
        return false;
    const double t = fit.values.gauss_markov_correlation_s;
    return t < curve.points.front().tau_s * options.gauss_markov_scan_below * 1.01 ||
           t > curve.points.back().tau_s * options.gauss_markov_scan_above / 1.01;
}

NoiseFitBootstrap bootstrap_noise_fit(const AllanCurve& curve, const NoiseFitOptions& options,
                                      const NoiseFitResult& fit,
                                      const BootstrapOptions& bootstrap) {
    if (bootstrap.replicas < 2)
        throw ConfigError("bootstrap: at least 2 replicas are needed for a spread");
    const FlickerStandIn flicker = flicker_stand_in(fit.values.bias_instability, curve);
    std::vector<std::optional<NoiseTermValues>> results(bootstrap.replicas);
    const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
    const auto threads = static_cast<std::size_t>(std::min<std::size_t>(
        bootstrap.threads ? bootstrap.threads : hardware, bootstrap.replicas));
    std::vector<std::thread> workers;
    std::vector<std::exception_ptr> errors(threads);
    for (std::size_t t = 0; t < threads; ++t) {
        workers.emplace_back([&, t] {
            try {
                for (std::size_t r = t; r < results.size(); r += threads)
                    results[r] = fit_replica(curve, options, fit.values, flicker,
                                             bootstrap.seed + static_cast<std::uint64_t>(r));
            } catch (...) {
                errors[t] = std::current_exception();
            }
        });
    }
    for (std::thread& w : workers) w.join();
    for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);

    NoiseFitBootstrap out;
    std::vector<NoiseTermValues> ok;
    for (const auto& r : results)
        if (r) ok.push_back(*r);
    out.replicas = ok.size();
    out.failed = results.size() - ok.size();
    if (ok.size() * 2 < results.size() || ok.size() < 2)
        throw DataError("bootstrap: the fit failed on " + std::to_string(out.failed) + " of " +
                        std::to_string(results.size()) +
                        " records drawn from the fitted model; its terms cannot be trusted");
    for (std::size_t k = 0; k < fit_quantity_count; ++k) {
        const auto q = static_cast<FitQuantity>(k);
        QuantityUncertainty u;
        if (fitted(options, q)) {
            double mean = 0.0, dropped = 0.0;
            for (const NoiseTermValues& v : ok) {
                mean += quantity(v, q);
                dropped += quantity(v, q) > 0.0 ? 0.0 : 1.0;
            }
            mean /= static_cast<double>(ok.size());
            double ss = 0.0;
            for (const NoiseTermValues& v : ok) ss += std::pow(quantity(v, q) - mean, 2);
            u.standard_error = std::sqrt(ss / static_cast<double>(ok.size() - 1));
            u.dropped_fraction = dropped / static_cast<double>(ok.size());
            const double value = quantity(fit.values, q);
            const double relative = value > 0.0 ? u.standard_error / value : 0.0;
            if (at_bound(curve, options, fit, q))
                u.determination = Determination::at_bound;
            else if (relative > 1.0 || u.dropped_fraction >= 0.25)
                u.determination = Determination::unidentified;
            else if (relative > 0.3)
                u.determination = Determination::weak;
            else
                u.determination = Determination::determined;
        }
        out.quantities.push_back(u);
    }
    return out;
}

} // namespace sensorflow::identification
