// Partial autocorrelations <-> AR polynomial coefficients (Levinson-Durbin step-up and
// step-down), and the unconstrained reparametrisation that keeps ARMA fits stationary and
// invertible (Barndorff-Nielsen and Schou 1973, Monahan 1984; statsmodels does the same).
//
// Sign convention everywhere: x_t = phi_1 x_{t-1} + ... + phi_p x_{t-p} + e_t.
// A polynomial 1 - phi_1 z - ... - phi_p z^p has all roots outside the unit circle exactly when
// every partial autocorrelation lies in (-1, 1).
#pragma once

#include <span>
#include <vector>

namespace sensorflow::identification {

/// AR coefficients from partial autocorrelations (step-up recursion).
std::vector<double> ar_from_partial_autocorrelations(std::span<const double> pacf);

/// Partial autocorrelations from AR coefficients (step-down recursion). Throws DataError when
/// the polynomial is not stationary (a partial autocorrelation reaches +-1).
std::vector<double> partial_autocorrelations_from_ar(std::span<const double> ar);

/// True when 1 - ar_1 z - ... has all roots strictly outside the unit circle.
bool is_stationary(std::span<const double> ar);

/// Unconstrained u in R^p -> stationary AR coefficients: pacf_k = u_k / sqrt(1 + u_k^2), then
/// step-up.
std::vector<double> constrain_stationary(std::span<const double> unconstrained);

/// Inverse of constrain_stationary (throws DataError when `ar` is not stationary).
std::vector<double> unconstrain_stationary(std::span<const double> ar);

/// MA coefficients theta of 1 + theta_1 z + ...: invertible iff -theta is a stationary AR.
std::vector<double> constrain_invertible(std::span<const double> unconstrained);
std::vector<double> unconstrain_invertible(std::span<const double> ma);
bool is_invertible(std::span<const double> ma);

} // namespace sensorflow::identification
