#!/usr/bin/python3
"""Reference maximum-likelihood fit for tests/identification_sinks (model_fit), by statsmodels.

A gyro-like series at 10 Hz, 4000 samples: white noise + a random walk (rate random walk) + a
first-order Gauss-Markov bias, drawn with numpy. statsmodels' UnobservedComponents with a local
level (random walk + irregular) and an AR(1) is the same state-space model:
    irregular variance        = white variance                      (sensorflow `white.variance`)
    level variance per step   = q dt                                (`random_walk.q`)
    ar.L1                     = exp(-dt / tau)                      (`gauss_markov.tau_s`)
    AR innovation variance    = sigma^2 (1 - phi^2)                 (`gauss_markov.sigma`)
initialised as sensorflow's filter is: the level approximately diffuse (variance 1e6, the
models' default_initial_variance), the AR state from its stationary distribution. Maximum
likelihood is invariant under this reparametrisation, so the estimates map one to one; the
standard errors map through the Jacobian (delta method on statsmodels' numerical-Hessian
covariance, cov_type = "approx", the same estimator as model_fit's).

Writes, under tests/reference/identification/:
  model_fit_series.csv       one value per line
  model_fit_reference.csv    quantity,value (estimates, standard errors, log-likelihood)

Run with Debian's Python: /usr/bin/python3 scripts/reference/identification_model_fit.py
"""
import pathlib
import warnings

import numpy as np
from statsmodels.tsa.statespace.initialization import Initialization
from statsmodels.tsa.statespace.structural import UnobservedComponents

OUT = pathlib.Path(__file__).resolve().parents[2] / "tests" / "reference" / "identification"
DT = 0.1
N = 4000
WHITE, Q, TAU, SIGMA = 2.5e-3, 1e-4, 5.0, 0.1


def simulate(rng):
    phi = np.exp(-DT / TAU)
    walk = np.cumsum(np.sqrt(Q * DT) * rng.standard_normal(N))
    gm = np.empty(N)
    gm[0] = SIGMA * rng.standard_normal()
    for k in range(1, N):
        gm[k] = phi * gm[k - 1] + SIGMA * np.sqrt(1 - phi * phi) * rng.standard_normal()
    return walk + gm + np.sqrt(WHITE) * rng.standard_normal(N)


def model(y):
    mod = UnobservedComponents(y, level="llevel", autoregressive=1)
    init = Initialization(mod.k_states)
    init.set(0, "approximate_diffuse", approximate_diffuse_variance=1e6)
    init.set(1, "stationary")
    mod.ssm.initialization = init
    # UnobservedComponents leaves the diffuse state's first observation out of log L (burn-in);
    # sensorflow's filter counts every observation, as statsmodels' llf_obs does.
    mod.ssm.loglikelihood_burn = 0
    mod.loglikelihood_burn = 0
    return mod


def to_sensorflow(p):
    """statsmodels (sigma2.irregular, sigma2.level, sigma2.ar, ar.L1) -> sensorflow's."""
    white, level, ar_var, phi = p
    return np.array([white, level / DT, -DT / np.log(phi), np.sqrt(ar_var / (1 - phi * phi))])


def main():
    rng = np.random.default_rng(20261218)
    y = simulate(rng)
    OUT.mkdir(parents=True, exist_ok=True)
    np.savetxt(OUT / "model_fit_series.csv", y, fmt="%.17g")
    mod = model(y)
    phi = np.exp(-DT / TAU)
    start = np.array([WHITE, Q * DT, SIGMA**2 * (1 - phi * phi), phi]) * 0.8
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = mod.fit(start_params=start, cov_type="approx", disp=False, maxiter=2000,
                      method="lbfgs", pgtol=1e-12, factr=10)
    est = to_sensorflow(res.params)
    # Jacobian of the map at the optimum, by central differences.
    jac = np.empty((4, 4))
    for j in range(4):
        h = 1e-6 * abs(res.params[j])
        up, down = res.params.copy(), res.params.copy()
        up[j] += h
        down[j] -= h
        jac[:, j] = (to_sensorflow(up) - to_sensorflow(down)) / (2 * h)
    se = np.sqrt(np.diag(jac @ res.cov_params() @ jac.T))
    names = ["white.variance", "rrw.q", "bias.tau_s", "bias.sigma"]
    rows = [f"{n},{v:.17g}" for n, v in zip(names, est)]
    rows += [f"{n}_se,{v:.17g}" for n, v in zip(names, se)]
    rows.append(f"log_likelihood,{res.llf:.17g}")
    # The likelihood at the truth, to check the filter itself (no optimiser involved).
    truth = np.array([WHITE, Q * DT, SIGMA**2 * (1 - phi * phi), phi])
    rows.append(f"log_likelihood_at_truth,{mod.loglike(truth):.17g}")
    with open(OUT / "model_fit_reference.csv", "w") as f:
        f.write("quantity,value\n" + "\n".join(rows) + "\n")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
