// The standard inertial noise terms (IEEE Std 952-1997, annex C; IEEE Std 1293 for
// accelerometers), their overlapping Allan variance, their units, and the discrete-time model
// components they imply for a stream sampled every dt = 1 / fs.
//
// Allan variance of a rate signal (unit u, e.g. deg/s), tau in s:
//   quantization          Q  [u s]          3 Q^2 / tau^2     (angle quantization, deg)
//   angle random walk     N  [u / sqrt(Hz)] N^2 / tau         (white rate noise)
//   bias instability      B  [u]            (2 ln 2 / pi) B^2 (flicker rate noise: the flat part
//                                                              of its curve, sigma = 0.664 B)
//   rate random walk      K  [u / sqrt(s)]  K^2 tau / 3
//   rate ramp             R  [u / s]        R^2 tau^2 / 2
//   first-order Gauss-Markov bias, stationary standard deviation sigma [u], correlation time
//   T [s] (exact, continuous time; Papoulis / El-Sheimy et al. 2008):
//     2 sigma^2 T / tau * (1 - T / (2 tau) * (3 - 4 exp(-tau/T) + exp(-2 tau/T)))
//     -> (2 sigma^2 / T) tau / 3 (a rate random walk) for tau << T,
//     -> 2 sigma^2 T / tau (an angle random walk) for tau >> T.
#pragma once

#include <optional>
#include <string>

namespace sensorflow::identification {

enum class NoiseTerm {
    quantization,
    angle_random_walk,
    bias_instability,
    rate_random_walk,
    rate_ramp
};

inline constexpr NoiseTerm all_noise_terms[] = {
    NoiseTerm::quantization, NoiseTerm::angle_random_walk, NoiseTerm::bias_instability,
    NoiseTerm::rate_random_walk, NoiseTerm::rate_ramp};

/// Allan variance of `term` with coefficient 1 (i.e. divided by the term's value squared).
double noise_term_allan_variance_shape(NoiseTerm term, double tau_s);

/// Exact overlapping Allan variance of a first-order Gauss-Markov rate process.
double gauss_markov_allan_variance(double sigma, double correlation_time_s, double tau_s);

const char* noise_term_name(NoiseTerm term);

/// A value with its unit, in the SI-second form and, when the rate unit is "<angle>/s", in the
/// per-hour form inertial data sheets use (deg/sqrt(h), deg/h, deg/h/sqrt(h), ...).
struct QuantityWithUnit {
    double value = 0.0;
    std::string unit;
    std::optional<double> hourly_value;
    std::string hourly_unit;
};

/// `value` of `term` for rate samples in `rate_unit` (may be empty: then units read "u").
QuantityWithUnit noise_term_with_unit(NoiseTerm term, double value, const std::string& rate_unit);

/// Fitted noise-term values in the rate unit per second (0 when a term is absent).
struct NoiseTermValues {
    double quantization = 0.0;               ///< Q [u s]
    double angle_random_walk = 0.0;          ///< N [u/sqrt(Hz)]
    double bias_instability = 0.0;           ///< B [u]
    double rate_random_walk = 0.0;           ///< K [u/sqrt(s)]
    double rate_ramp = 0.0;                  ///< R [u/s]
    double gauss_markov_sigma = 0.0;         ///< [u], 0 when no hump was fitted
    double gauss_markov_correlation_s = 0.0; ///< T [s]

    double value(NoiseTerm term) const;
};

/// The discrete-time components, for samples every dt = 1 / fs, that reproduce the continuous
/// noise terms exactly (for the sampled rate):
///   white measurement noise       variance N^2 fs           (= N^2 / dt)
///   rate random walk              per-step variance K^2 dt
///   Gauss-Markov                  b_{k+1} = phi b_k + w_k, phi = exp(-dt/T),
///                                 var(w) = sigma^2 (1 - phi^2), stationary variance sigma^2
///   quantization                  white angle noise of variance Q^2, i.e. rate noise
///                                 (q_k - q_{k-1}) / dt: an MA(1) of variance 2 Q^2 / dt^2
///   rate ramp                     slope R: the rate grows by R dt per step
/// Bias instability (flicker noise) has no finite-dimensional exact model; it is reported but
/// left out (a Gauss-Markov state with T near the bottom of the Allan curve is the usual
/// approximation, and fit_allan_noise can fit one).
struct DiscreteNoiseModel {
    double sample_period_s = 0.0;
    double white_variance = 0.0;
    double random_walk_step_variance = 0.0;
    double gauss_markov_phi = 0.0;
    double gauss_markov_step_variance = 0.0;
    double gauss_markov_variance = 0.0;
    double quantization_angle_variance = 0.0;
    double ramp_step = 0.0;
};

DiscreteNoiseModel discretize(const NoiseTermValues& terms, double sample_rate_hz);

} // namespace sensorflow::identification
