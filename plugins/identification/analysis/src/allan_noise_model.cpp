#include "sensorflow/identification/allan_noise_model.hpp"

#include "sensorflow/errors.hpp"
#include "sensorflow/identification/data_checks.hpp"

#include <boost/math/constants/constants.hpp>

#include <cmath>

namespace sensorflow::identification {

double noise_term_allan_variance_shape(NoiseTerm term, double tau_s) {
    switch (term) {
    case NoiseTerm::quantization:
        return 3.0 / (tau_s * tau_s);
    case NoiseTerm::angle_random_walk:
        return 1.0 / tau_s;
    case NoiseTerm::bias_instability:
        return 2.0 * boost::math::constants::ln_two<double>() /
               boost::math::constants::pi<double>();
    case NoiseTerm::rate_random_walk:
        return tau_s / 3.0;
    case NoiseTerm::rate_ramp:
        return tau_s * tau_s / 2.0;
    }
    return 0.0;
}

double gauss_markov_allan_variance(double sigma, double correlation_time_s, double tau_s) {
    if (!(correlation_time_s > 0.0) || !(tau_s > 0.0)) {
        throw ConfigError("Gauss-Markov Allan variance needs positive correlation time and tau");
    }
    const double x = tau_s / correlation_time_s;
    const double q = 2.0 * sigma * sigma / correlation_time_s; // continuous driving-noise density
    if (x < 1e-3) {
        // The closed form cancels ~x^2 of its digits here; the Taylor series does not.
        return q * tau_s * (1.0 / 3.0 - x / 4.0 + 7.0 * x * x / 60.0 - x * x * x / 24.0);
    }
    return q * correlation_time_s * correlation_time_s / tau_s *
           (1.0 - (3.0 - 4.0 * std::exp(-x) + std::exp(-2.0 * x)) / (2.0 * x));
}

const char* noise_term_name(NoiseTerm term) {
    switch (term) {
    case NoiseTerm::quantization:
        return "quantization";
    case NoiseTerm::angle_random_walk:
        return "angle random walk";
    case NoiseTerm::bias_instability:
        return "bias instability";
    case NoiseTerm::rate_random_walk:
        return "rate random walk";
    case NoiseTerm::rate_ramp:
        return "rate ramp";
    }
    return "noise term";
}

QuantityWithUnit noise_term_with_unit(NoiseTerm term, double value, const std::string& rate_unit) {
    const std::string u = rate_unit.empty() ? "u" : rate_unit;
    QuantityWithUnit q;
    q.value = value;
    // "<angle>/s" rates get the per-hour forms; others (m/s^2, V) only the per-second one.
    const bool per_second = u.size() > 2 && u.compare(u.size() - 2, 2, "/s") == 0;
    const std::string angle = per_second ? u.substr(0, u.size() - 2) : std::string();
    switch (term) {
    case NoiseTerm::quantization:
        q.unit = per_second ? angle : u + " s";
        break;
    case NoiseTerm::angle_random_walk:
        q.unit = u + "/sqrt(Hz)";
        if (per_second) {
            q.hourly_value = value * 60.0;
            q.hourly_unit = angle + "/sqrt(h)";
        }
        break;
    case NoiseTerm::bias_instability:
        q.unit = u;
        if (per_second) {
            q.hourly_value = value * 3600.0;
            q.hourly_unit = angle + "/h";
        }
        break;
    case NoiseTerm::rate_random_walk:
        q.unit = u + "/sqrt(s)";
        if (per_second) {
            q.hourly_value = value * 3600.0 * 60.0;
            q.hourly_unit = angle + "/h/sqrt(h)";
        }
        break;
    case NoiseTerm::rate_ramp:
        q.unit = u + "/s";
        if (per_second) {
            q.hourly_value = value * 3600.0 * 3600.0;
            q.hourly_unit = angle + "/h^2";
        }
        break;
    }
    return q;
}

double NoiseTermValues::value(NoiseTerm term) const {
    switch (term) {
    case NoiseTerm::quantization:
        return quantization;
    case NoiseTerm::angle_random_walk:
        return angle_random_walk;
    case NoiseTerm::bias_instability:
        return bias_instability;
    case NoiseTerm::rate_random_walk:
        return rate_random_walk;
    case NoiseTerm::rate_ramp:
        return rate_ramp;
    }
    return 0.0;
}

DiscreteNoiseModel discretize(const NoiseTermValues& terms, double sample_rate_hz) {
    require_sample_rate(sample_rate_hz);
    const double dt = 1.0 / sample_rate_hz;
    DiscreteNoiseModel model;
    model.sample_period_s = dt;
    model.white_variance = terms.angle_random_walk * terms.angle_random_walk * sample_rate_hz;
    model.random_walk_step_variance = terms.rate_random_walk * terms.rate_random_walk * dt;
    if (terms.gauss_markov_sigma > 0.0 && terms.gauss_markov_correlation_s > 0.0) {
        model.gauss_markov_phi = std::exp(-dt / terms.gauss_markov_correlation_s);
        model.gauss_markov_variance = terms.gauss_markov_sigma * terms.gauss_markov_sigma;
        // -expm1(-2 dt/T) = 1 - phi^2 without cancellation when dt << T.
        model.gauss_markov_step_variance =
            model.gauss_markov_variance * -std::expm1(-2.0 * dt / terms.gauss_markov_correlation_s);
    }
    model.quantization_angle_variance = terms.quantization * terms.quantization;
    model.ramp_step = terms.rate_ramp * dt;
    return model;
}

} // namespace sensorflow::identification
