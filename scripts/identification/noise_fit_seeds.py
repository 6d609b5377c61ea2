#!/usr/bin/python3
"""The Allan fit and the maximum-likelihood fit over 8 simulated 4 h records with known terms
(graphs/identification/static_gyro_noise_fits.toml, seeds 1-8): per term, the worst error, how
often the truth lies within 2 standard errors, and the mean reported standard error against the
spread actually seen over the seeds. Prints the README's table (Markdown).

    /usr/bin/python3 scripts/identification/noise_fit_seeds.py [SENSORFLOW]   # ~2 min, 2 cores

Uses build/bin/sensorflow (or the path given); needs numpy.
"""
import pathlib
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[2]
GRAPH = REPO / "graphs" / "identification" / "static_gyro_noise_fits.toml"
TRUTH = {"N": 0.005, "K": 1e-4, "sigma": 0.002, "tau": 100.0}


def run(binary, seed, folder):
    out = subprocess.run([binary, "run", str(GRAPH), "--out", f"{folder}/s{seed}", "--set",
                          f"gyro.seed={seed}"], capture_output=True, text=True, check=True).stdout
    return {m[1]: float(m[2]) for m in re.finditer(r"^(\S+) = (\S+)", out, re.M)}


def terms(r):
    """(estimate, standard error) per term, for both fits, in the truth's parametrisation."""
    q, q_se = r["ml.rrw.q"], r["ml.rrw.q_se"]
    n2, n2_se = r["ml.arw.variance"], r["ml.arw.variance_se"]
    return {
        "allan": {"N": (r["allan.angle_random_walk"], r["allan.angle_random_walk_std"]),
                  "K": (r["allan.rate_random_walk"], r["allan.rate_random_walk_std"]),
                  "sigma": (r["allan.gauss_markov_sigma"], r["allan.gauss_markov_sigma_std"]),
                  "tau": (r["allan.gauss_markov_tau_s"], r["allan.gauss_markov_tau_s_std"])},
        # N = sqrt(variance / fs), K = sqrt(q): standard errors by the delta method.
        "ml": {"N": (np.sqrt(n2 / 100.0), n2_se / (2 * np.sqrt(n2 * 100.0))),
               "K": (np.sqrt(q), q_se / (2 * np.sqrt(q))),
               "sigma": (r["ml.bias.sigma"], r["ml.bias.sigma_se"]),
               "tau": (r["ml.bias.tau_s"], r["ml.bias.tau_s_se"])},
    }


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else str(REPO / "build" / "bin" / "sensorflow")
    with tempfile.TemporaryDirectory() as folder, ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda s: terms(run(binary, s, folder)), range(1, 9)))
    print("| term (truth) | fit | worst error | truth within 2 SE | mean SE / spread over seeds |")
    print("|---|---|---:|---:|---:|")
    names = {"N": "angle random walk N (0.005 deg/s/sqrt(Hz))",
             "K": "rate random walk K (1e-4 deg/s/sqrt(s))",
             "sigma": "Gauss-Markov sigma (0.002 deg/s)", "tau": "Gauss-Markov tau (100 s)"}
    for key, truth in TRUTH.items():
        for fit in ("allan", "ml"):
            v = np.array([r[fit][key] for r in results])
            est, se = v[:, 0], v[:, 1]
            worst = np.max(np.abs(est / truth - 1)) * 100
            inside = int(np.sum(np.abs(est - truth) <= 2 * se))
            ratio = se.mean() / est.std(ddof=1)
            label = names[key] if fit == "allan" else ""
            fit_name = "Allan + bootstrap" if fit == "allan" else "maximum likelihood"
            print(f"| {label} | {fit_name} | {worst:.1f} % | {inside} / 8 | {ratio:.2f} |")


if __name__ == "__main__":
    main()
