#!/usr/bin/python3
"""Reference vectors for sensorflow's linear Kalman filter and RTS smoother, from statsmodels.

statsmodels' state-space filter/smoother is an independent implementation; with fixed matrices it
reproduces a linear KF to round-off. Each case simulates a short series (fixed seed) from matrices
written out here from the formulas in docs/models.md (not from sensorflow's code), runs
statsmodels, and writes tests/reference/kalman/<case>.csv with the columns

    t, z_0..z_{m-1}, filtered x_0..x_{n-1}, filtered P (upper triangle, row by row),
    smoothed x, smoothed P (upper triangle), llf

The matching C++ tests (tests/estimation/test_statsmodels_oracle.cpp) state the same models in the
model-file syntax and must agree to 1e-9.

statsmodels traps handled here (each silently skews a comparison):
  * timing_init_filtered = True: our x0/P0 are x_{0|0}, P_{0|0} (statsmodels' default would take
    them as the predicted a_1, P_1);
  * the ATTRIBUTE tolerance = 0 (filter(tolerance=...) is ignored): otherwise statsmodels stops
    updating P once it looks converged;
  * loglikelihood_burn = 0 after initialize_known, so that llf_obs covers every sample.

Run:  /usr/bin/python3 scripts/reference/kalman_statsmodels.py   (from the repository root)
"""
import os

import numpy as np
from statsmodels.tsa.statespace.kalman_smoother import KalmanSmoother

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "reference", "kalman")


def block_diag(*blocks):
    n = sum(b.shape[0] for b in blocks)
    out = np.zeros((n, n))
    i = 0
    for b in blocks:
        k = b.shape[0]
        out[i:i + k, i:i + k] = b
        i += k
    return out


def lyapunov(phi, q):
    n = phi.shape[0]
    vec = np.linalg.solve(np.eye(n * n) - np.kron(phi, phi), q.reshape(-1, order="F"))
    p = vec.reshape(n, n, order="F")
    return 0.5 * (p + p.T)


def gauss_markov_paper(alpha):
    return np.array([[np.exp(-alpha)]]), np.array([[alpha ** 2 * (1 - np.exp(-2 * alpha))]])


def gauss_markov_physical(tau, sigma, dt):
    return np.array([[np.exp(-dt / tau)]]), np.array([[sigma ** 2 * (1 - np.exp(-2 * dt / tau))]])


def ramp(dt):
    return np.array([[1.0, dt], [0.0, 1.0]]), np.zeros((2, 2))


def integrated_random_walk_continuous(q, dt):
    return (np.array([[1.0, dt], [0.0, 1.0]]),
            q * np.array([[dt ** 3 / 3, dt ** 2 / 2], [dt ** 2 / 2, dt]]))


def arma_companion(ar, ma, variance):
    r = max(len(ar), len(ma) + 1)
    phi = np.zeros((r, r))
    phi[:len(ar), 0] = ar
    phi[:-1, 1:] += np.eye(r - 1)
    g = np.zeros(r)
    g[0] = 1.0
    g[1:len(ma) + 1] = ma
    return phi, variance * np.outer(g, g)


def simulate(rng, phi, q, design, r, x0, p0, nobs):
    """design: (m, n) or (m, n, nobs)."""
    n = phi.shape[0]
    m = r.shape[0]
    x = rng.multivariate_normal(x0, p0, method="eigh") if np.any(p0) else np.array(x0, float)
    z = np.empty((nobs, m))
    for k in range(nobs):
        x = phi @ x + rng.multivariate_normal(np.zeros(n), q, method="eigh")
        h = design[:, :, k] if design.ndim == 3 else design
        z[k] = h @ x + rng.multivariate_normal(np.zeros(m), r, method="eigh")
    return z


def run_statsmodels(z, phi, q, design, r, x0, p0):
    nobs, m = z.shape
    n = phi.shape[0]
    ssm = KalmanSmoother(k_endog=m, k_states=n, k_posdef=n)
    ssm.bind(np.ascontiguousarray(z))
    ssm["design"] = design
    ssm["obs_cov"] = r
    ssm["transition"] = phi
    ssm["selection"] = np.eye(n)
    ssm["state_cov"] = q
    ssm.initialize_known(np.asarray(x0, float), np.asarray(p0, float))
    ssm.timing_init_filtered = True
    ssm.tolerance = 0
    ssm.loglikelihood_burn = 0
    return ssm.smooth()


def write_case(name, t, z, res):
    n = res.filtered_state.shape[0]
    iu = np.triu_indices(n)
    cols = [t[:, None], z,
            res.filtered_state.T,
            np.stack([res.filtered_state_cov[:, :, k][iu] for k in range(len(t))]),
            res.smoothed_state.T,
            np.stack([res.smoothed_state_cov[:, :, k][iu] for k in range(len(t))]),
            res.llf_obs[:, None]]
    data = np.hstack(cols)
    m = z.shape[1]
    header = (["t"] + [f"z{i}" for i in range(m)] + [f"x{i}" for i in range(n)]
              + [f"P{i}{j}" for i, j in zip(*iu)] + [f"xs{i}" for i in range(n)]
              + [f"Ps{i}{j}" for i, j in zip(*iu)] + ["llf"])
    os.makedirs(OUT, exist_ok=True)
    np.savetxt(os.path.join(OUT, name + ".csv"), data, delimiter=",", header=",".join(header),
               comments="", fmt="%.17g")
    print(f"{name}: {len(t)} samples, {n} states, {m} measurements, llf {res.llf:.6f}")


def case_fig1():
    # Paper figure 1: Gauss-Markov (paper form, alpha = 0.01) + white noise 0.01.
    rng = np.random.default_rng(1)
    nobs, dt = 400, 1.0
    phi, q = gauss_markov_paper(0.01)
    design = np.array([[1.0]])
    r = np.array([[0.01]])
    x0, p0 = [0.0], lyapunov(phi, q)
    z = simulate(rng, phi, q, design, r, x0, p0, nobs)
    write_case("fig1", dt * np.arange(nobs), z, run_statsmodels(z, phi, q, design, r, x0, p0))


def case_fig2():
    # Paper figure 2: ramp (per sample, true slope 0.001) + Gauss-Markov (tau 20 s, sigma 0.05,
    # dt 0.1 s) + white noise 0.1; the filter starts from the wrong slope 10.
    rng = np.random.default_rng(2)
    nobs, dt = 200, 0.1
    phi_r, q_r = ramp(1.0)
    phi_g, q_g = gauss_markov_physical(20.0, 0.05, dt)
    phi, q = block_diag(phi_r, phi_g), block_diag(q_r, q_g)
    design = np.array([[1.0, 0.0, 1.0]])
    r = np.array([[0.1]])
    z = simulate(rng, phi, q, design, r, [0.0, 0.001, 0.0], block_diag(np.zeros((2, 2)), lyapunov(phi_g, q_g)), nobs)
    x0 = [0.0, 10.0, 0.0]
    # P0 = 100 on the ramp (std 10, so the slope 10 is a 1-sigma error). With 1e4, statsmodels'
    # smoothed covariances of the first samples lose ~1e-8 absolute to cancellation (checked
    # against a 50-digit RTS with mpmath; sensorflow agreed with that one), above our 1e-9.
    p0 = block_diag(100.0 * np.eye(2), lyapunov(phi_g, q_g))
    write_case("fig2", dt * np.arange(nobs), z, run_statsmodels(z, phi, q, design, r, x0, p0))


def case_two_sines():
    # Paper figure 3: two sines with random-walk amplitudes, H time-varying.
    # Sine a: 0.5 Hz, unknown phase (states sin, cos), amplitude density q = 1e-3 (var q dt).
    # Sine b: 1.3 Hz, known phase 0.3 rad (one amplitude), variance per step 1e-5. White 0.05.
    rng = np.random.default_rng(3)
    nobs, dt = 200, 0.05
    t = dt * np.arange(nobs)
    phi = np.eye(3)
    q = np.diag([1e-3 * dt, 1e-3 * dt, 1e-5])
    design = np.zeros((1, 3, nobs))
    design[0, 0] = np.sin(2 * np.pi * 0.5 * t)
    design[0, 1] = np.cos(2 * np.pi * 0.5 * t)
    design[0, 2] = np.sin(2 * np.pi * 1.3 * t + 0.3)
    r = np.array([[0.05]])
    z = simulate(rng, phi, q, design, r, [1.0, 0.5, 0.8], np.zeros((3, 3)), nobs)
    x0, p0 = [0.0, 0.0, 0.0], np.diag([4.0, 4.0, 4.0])
    write_case("two_sines", t, z, run_statsmodels(z, phi, q, design, r, x0, p0))


def case_gaps():
    # Integrated random walk (continuous, q = 0.01, dt = 0.2) + the paper's ARMA offset model
    # (section 4.2 explicit matrices, var w = 0.01) + white 0.02, with NaN gaps.
    rng = np.random.default_rng(4)
    nobs, dt = 200, 0.2
    phi_i, q_i = integrated_random_walk_continuous(0.01, dt)
    phi_a = np.array([[1.0, 1.0], [-0.5, 0.0]])
    g = np.array([1.1, -0.5])
    q_a = 0.01 * np.outer(g, g)
    phi, q = block_diag(phi_i, phi_a), block_diag(q_i, q_a)
    design = np.array([[1.0, 0.0, 1.0, 0.0]])
    r = np.array([[0.02]])
    p0 = block_diag(100.0 * np.eye(2), lyapunov(phi_a, q_a))
    z = simulate(rng, phi, q, design, r, [0.0, 0.0, 0.0, 0.0], block_diag(np.zeros((2, 2)), lyapunov(phi_a, q_a)), nobs)
    z[50:70] = np.nan
    z[150] = np.nan
    z[197:] = np.nan
    write_case("gaps", dt * np.arange(nobs), z, run_statsmodels(z, phi, q, design, r, [0.0] * 4, p0))


def case_two_channels():
    # Two measurements: a common random walk (0.01 per step) seen by both, a Gauss-Markov (paper
    # form alpha = 0.05) on channel 0 only, an ARMA(2,1) from coefficients (ar 0.6 -0.2, ma 0.3,
    # var 0.02) on channel 1 only; white noises 0.04 (ch 0), 0.09 (ch 1) and a shared 0.01 (both,
    # so R has an off-diagonal term). Channel 1 is partly missing, both are missing once.
    rng = np.random.default_rng(5)
    nobs, dt = 200, 1.0
    phi_w, q_w = np.eye(1), np.array([[0.01]])
    phi_g, q_g = gauss_markov_paper(0.05)
    phi_a, q_a = arma_companion([0.6, -0.2], [0.3], 0.02)
    phi, q = block_diag(phi_w, phi_g, phi_a), block_diag(q_w, q_g, q_a)
    design = np.array([[1.0, 1.0, 0.0, 0.0], [1.0, 0.0, 1.0, 0.0]])
    r = np.array([[0.04 + 0.01, 0.01], [0.01, 0.09 + 0.01]])
    # 100, not 1e6: with 1e6 S is so ill-conditioned at the first samples that llf_obs agrees
    # only to ~1e-9 between any two correct implementations.
    p0 = block_diag(np.array([[100.0]]), lyapunov(phi_g, q_g), lyapunov(phi_a, q_a))
    z = simulate(rng, phi, q, design, r, [0.0] * 4, block_diag(np.array([[1.0]]), lyapunov(phi_g, q_g), lyapunov(phi_a, q_a)), nobs)
    z[30:60, 1] = np.nan
    z[120:125, 1] = np.nan
    z[100, :] = np.nan
    z[140, 0] = np.nan
    write_case("two_channels", dt * np.arange(nobs), z, run_statsmodels(z, phi, q, design, r, [0.0] * 4, p0))


if __name__ == "__main__":
    case_fig1()
    case_fig2()
    case_two_sines()
    case_gaps()
    case_two_channels()
