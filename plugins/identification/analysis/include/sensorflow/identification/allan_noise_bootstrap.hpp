// Standard errors of the Allan noise-term fit by parametric bootstrap.
//
// The points of an Allan curve are not independent (every cluster time is computed from the
// same samples, and neighbouring ones share most of their terms), so the covariance of the
// weighted least-squares fit, which treats them as independent, claims far too much. The
// bootstrap does not need that covariance: it draws `replicas` new records of the same length
// and rate from the fitted model, computes each one's overlapping Allan curve on the same cluster
// sizes (streamed, in memory bounded by the largest cluster size), fits it with the same options,
// and reports the spread of the replicas' estimates. A term that the curve cannot tell from the
// others (a Gauss-Markov hump under a rate random walk, a rate random walk under a ramp) shows as
// a spread as large as the term, or as replicas in which the fit drops it.
//
// The records drawn (rate samples y_k every dt = 1 / fs, independent components):
//   quantization        (q_k - q_{k-1}) / dt, q white of variance Q^2
//   angle random walk   white of variance N^2 fs
//   bias instability    a sum of Gauss-Markov processes, time constants two per decade from
//                       tau_min / 10 to 10 tau_max, variances fitted (NNLS) so that their Allan
//                       variance is the flat (2 ln 2 / pi) B^2 over the curve's cluster times
//                       (flicker noise has no finite state form; this is the usual stand-in)
//   rate random walk    steps of variance K^2 dt
//   rate ramp           R k dt (deterministic)
//   Gauss-Markov        phi = exp(-dt / T), steps of variance sigma^2 (1 - phi^2), stationary start
// Replica r uses std::mt19937_64 seeded with seed + r, so the result does not depend on the
// number of threads.
#pragma once

#include "sensorflow/identification/allan_noise_fit.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sensorflow::identification {

/// The seven fitted quantities of NoiseTermValues, in this order.
enum class FitQuantity {
    quantization,
    angle_random_walk,
    bias_instability,
    rate_random_walk,
    rate_ramp,
    gauss_markov_sigma,
    gauss_markov_correlation_time
};
inline constexpr std::size_t fit_quantity_count = 7;

double& quantity(NoiseTermValues& values, FitQuantity q);
double quantity(const NoiseTermValues& values, FitQuantity q);
/// Report key: quantization, angle_random_walk, ..., gauss_markov_sigma, gauss_markov_tau_s.
const char* quantity_key(FitQuantity q);

struct BootstrapOptions {
    std::size_t replicas = 50;
    std::uint64_t seed = 1;
    unsigned threads = 0; ///< 0: std::thread::hardware_concurrency()
};

/// How well the curve determines one quantity.
enum class Determination {
    determined,   ///< relative standard error below 0.3
    weak,         ///< relative standard error 0.3 .. 1
    unidentified, ///< relative standard error above 1, or dropped by a quarter of the replicas
    at_bound,  ///< the fit put it at a bound: 0 (dropped), or a correlation time at the scan edge
    not_fitted ///< not among the fitted terms
};
const char* determination_name(Determination d);

struct QuantityUncertainty {
    double standard_error = 0.0;   ///< standard deviation of the replicas' estimates
    double dropped_fraction = 0.0; ///< replicas whose fit put it at 0
    Determination determination = Determination::not_fitted;
};

struct NoiseFitBootstrap {
    std::size_t replicas = 0;                    ///< replicas whose fit succeeded
    std::size_t failed = 0;                      ///< replicas whose fit threw (counted, not used)
    std::vector<QuantityUncertainty> quantities; ///< fit_quantity_count entries, FitQuantity order
    const QuantityUncertainty& operator[](FitQuantity q) const {
        return quantities[static_cast<std::size_t>(q)];
    }
};

/// Whether the fit left `q` at a bound: a fitted term at 0 (NNLS dropped it), or the
/// Gauss-Markov correlation time within 1 % of the ends of its scan range.
bool at_bound(const AllanCurve& curve, const NoiseFitOptions& options, const NoiseFitResult& fit,
              FitQuantity q);

/// `fit` is fit_allan_noise(curve, options). Throws ConfigError for replicas < 2; DataError
/// when fewer than half of the replicas could be fitted.
NoiseFitBootstrap bootstrap_noise_fit(const AllanCurve& curve, const NoiseFitOptions& options,
                                      const NoiseFitResult& fit,
                                      const BootstrapOptions& bootstrap = {});

/// The Gauss-Markov time constants and variances that stand in for bias instability B over the
/// cluster times of `curve` (see the file comment); exposed for tests.
struct FlickerStandIn {
    std::vector<double> correlation_times_s;
    std::vector<double> variances;
};
FlickerStandIn flicker_stand_in(double bias_instability, const AllanCurve& curve);

} // namespace sensorflow::identification
