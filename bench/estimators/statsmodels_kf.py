#!/usr/bin/python3
"""statsmodels' state-space Kalman filter on the estimator benchmark's 3-state model.

The model is the one sensorflow_bench_estimators times through the `kalman` block: a ramp with
physical units (value, slope; q = 1e-6), a Gauss-Markov process (tau_s = 2, sigma = 0.05) and
white measurement noise (variance 1e-2), sampled at 1024 Hz. The matrices are fixed; only
`ssm.filter()` is timed (thread CPU time, best of the repetitions): with statsmodels' default
storage; keeping only the filtered mean and the likelihood (closer to what the block keeps); and
the same with the steady-state shortcut off (tolerance = 0), as the sensorflow filter runs.

Usage:
  /usr/bin/python3 statsmodels_kf.py [--samples N] [--reps R] [--default-reps R]
                                     [--model model.txt --data data.f64]

With --model (lines "name v1 v2 ...": phi, q, h, hs, r, x0, p0, row after row) and --data (raw
little-endian float64 measurements) the matrices and the data are the benchmark's own; without
them the script builds the same model and draws its own data. The default storage keeps every
covariance (about 250 bytes per sample here), so it gets fewer repetitions. Prints
"name value" lines: statsmodels_samples_per_s, statsmodels_conserve_samples_per_s,
statsmodels_exact_samples_per_s, statsmodels_converged_at (the sample where P stopped being
updated), statsmodels_version, check and check_exact (the last filtered signal).
"""
import argparse
import math
import sys
import time

import numpy as np
import statsmodels
import statsmodels.api as sm
from statsmodels.tsa.statespace import kalman_filter as kf


def model_from_formulas():
    # Same discretization as sensorflow's `ramp` (q, physical units) and `gauss_markov` (tau_s,
    # sigma) components for one sample period.
    dt = 1.0 / 1024.0
    q, tau, sigma, white = 1e-6, 2.0, 0.05, 1e-2
    a = math.exp(-dt / tau)
    phi = np.array([[1.0, dt, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, a]])
    qm = np.zeros((3, 3))
    qm[:2, :2] = q * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
    qm[2, 2] = sigma**2 * (1.0 - math.exp(-2.0 * dt / tau))
    return {
        "phi": phi,
        "q": qm,
        "h": np.array([[1.0, 0.0, 1.0]]),
        "hs": np.array([[1.0, 0.0, 0.0]]),
        "r": np.array([[white]]),
        "x0": np.zeros(3),
        "p0": np.diag([100.0, 100.0, sigma**2]),
    }


def read_model(path):
    values = {}
    with open(path) as f:
        for line in f:
            parts = line.split()
            if parts:
                values[parts[0]] = np.array([float(v) for v in parts[1:]])
    n = int(round(math.sqrt(values["phi"].size)))
    return {
        "phi": values["phi"].reshape(n, n),
        "q": values["q"].reshape(n, n),
        "h": values["h"].reshape(1, n),
        "hs": values["hs"].reshape(1, n),
        "r": values["r"].reshape(1, 1),
        "x0": values["x0"],
        "p0": values["p0"].reshape(n, n),
    }


def filter_model(z, m):
    n = m["phi"].shape[0]
    mod = sm.tsa.statespace.MLEModel(z, k_states=n)
    mod["design"] = m["h"]
    mod["obs_cov"] = m["r"]
    mod["transition"] = m["phi"]
    mod["selection"] = np.eye(n)
    mod["state_cov"] = m["q"]
    # sensorflow's initial state is x0|0 (the filter predicts before the first sample).
    mod.ssm.timing_init_filtered = True
    mod.ssm.initialize_known(m["x0"], m["p0"])
    return mod.ssm


def best_time(ssm, reps):
    best, result = float("inf"), None
    for _ in range(reps):
        t0 = time.thread_time()
        result = ssm.filter()
        best = min(best, time.thread_time() - t0)
    return best, result


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=1 << 21)
    ap.add_argument("--reps", type=int, default=3, help="repetitions, filtered mean only")
    ap.add_argument("--default-reps", type=int, default=1, help="repetitions, default storage")
    ap.add_argument("--model", help="the benchmark's matrices")
    ap.add_argument("--data", help="the benchmark's measurements (float64)")
    a = ap.parse_args()
    n = a.samples
    if (a.model is None) != (a.data is None):
        sys.exit("--model and --data go together")
    if a.model:
        m = read_model(a.model)
        z = np.fromfile(a.data, dtype="<f8")
        if z.size != n:
            sys.exit(f"{a.data} holds {z.size} samples, not {n}")
    else:
        m = model_from_formulas()
        rng = np.random.default_rng(1)
        t = np.arange(n) / 1024.0
        z = 0.5 + 0.2 * t + 0.05 * rng.standard_normal(n) + 0.1 * rng.standard_normal(n)

    ssm = filter_model(z, m)
    t_default, res = best_time(ssm, max(1, a.default_reps))
    check = float(m["hs"][0] @ res.filtered_state[:, -1])
    del res

    ssm.set_conserve_memory(
        kf.MEMORY_NO_FORECAST
        | kf.MEMORY_NO_PREDICTED
        | kf.MEMORY_NO_FILTERED_COV
        | kf.MEMORY_NO_GAIN
        | kf.MEMORY_NO_SMOOTHING
        | kf.MEMORY_NO_STD_FORECAST
    )
    t_conserve, res = best_time(ssm, max(1, a.reps))
    check_conserve = float(m["hs"][0] @ res.filtered_state[:, -1])
    if not math.isclose(check, check_conserve, rel_tol=1e-12, abs_tol=1e-12):
        sys.exit(f"the two storage settings disagree: {check!r} vs {check_conserve!r}")
    converged = int(res.period_converged)
    del res

    # By default statsmodels stops updating P once it has converged to its steady state (the
    # sensorflow filter never does); tolerance 0 turns that off, which makes the filters compute
    # the same thing, so the last filtered signal can be compared closely.
    ssm.tolerance = 0.0
    t_exact, res = best_time(ssm, max(1, a.reps))
    check_exact = float(m["hs"][0] @ res.filtered_state[:, -1])

    print(f"statsmodels_samples_per_s {n / t_default:.6g}")
    print(f"statsmodels_conserve_samples_per_s {n / t_conserve:.6g}")
    print(f"statsmodels_exact_samples_per_s {n / t_exact:.6g}")
    print(f"statsmodels_converged_at {converged}")
    print(f"statsmodels_version {statsmodels.__version__}")
    print(f"check {check!r}")
    print(f"check_exact {check_exact!r}")


if __name__ == "__main__":
    main()
