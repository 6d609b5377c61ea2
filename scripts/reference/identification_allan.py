#!/usr/bin/python3
"""Reference Allan-family deviations for tests/identification.

Independent of the C++ implementation on purpose: cluster averages come from direct summation
(np.convolve with a box), not from cumulative sums, and each deviation is the textbook formula
(IEEE Std 952 / NIST SP 1065) written in terms of those averages.

Writes, under tests/reference/identification/:
  allan_series_<name>.csv   one rate sample per line (the input, so C++ needs no numpy RNG)
  allan_reference.csv       series,kind,m,tau_s,deviation

Run with Debian's Python: /usr/bin/python3 scripts/reference/identification_allan.py
"""
import pathlib

import numpy as np

OUT = pathlib.Path(__file__).resolve().parents[2] / "tests" / "reference" / "identification"
SAMPLE_RATE_HZ = 100.0


def cluster_averages(y, m):
    """ybar[j] = mean(y[j : j + m]) for j = 0 .. n - m."""
    return np.convolve(y, np.ones(m), mode="valid") / m


def overlapping_allan_variance(y, m):
    ybar = cluster_averages(y, m)
    d = ybar[m:] - ybar[:-m]
    return 0.5 * np.mean(d * d)


def modified_allan_variance(y, m):
    ybar = cluster_averages(y, m)
    d = ybar[m:] - ybar[:-m]  # d[i] for i = 0 .. n - 2m
    # Inner sums over m consecutive second differences, one per start j = 0 .. n - 3m + 1.
    inner = np.convolve(d, np.ones(m), mode="valid")
    return 0.5 * np.mean(inner * inner) / (m * m)


def overlapping_hadamard_variance(y, m):
    ybar = cluster_averages(y, m)
    d = ybar[2 * m:] - 2.0 * ybar[m:-m] + ybar[:-2 * m]
    return np.mean(d * d) / 6.0


KINDS = {
    "overlapping": (overlapping_allan_variance, 2),
    "modified": (modified_allan_variance, 3),
    "hadamard": (overlapping_hadamard_variance, 3),
}


def make_series():
    rng = np.random.default_rng(20240611)
    white = 0.3 * rng.standard_normal(3000)
    random_walk = np.cumsum(0.01 * rng.standard_normal(2500))
    # A gyro-like mix: white noise, a random walk, a first-order Gauss-Markov bias, an offset,
    # and output quantization (so that the numbers are not all "nice").
    n = 4000
    gm = np.zeros(n)
    phi = np.exp(-1.0 / 150.0)
    for k in range(1, n):
        gm[k] = phi * gm[k - 1] + 0.05 * np.sqrt(1 - phi * phi) * rng.standard_normal()
    mix = (2.5 + 0.2 * rng.standard_normal(n) + np.cumsum(0.002 * rng.standard_normal(n)) + gm)
    mix = np.round(mix / 0.01) * 0.01
    return {"white": white, "random_walk": random_walk, "mix": mix}


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    series = make_series()
    rows = []
    for name, y in series.items():
        np.savetxt(OUT / f"allan_series_{name}.csv", y, fmt="%.17g")
        n = y.size
        for kind, (variance, spans) in KINDS.items():
            sizes = sorted(set([2 ** k for k in range(20)] + [3, 5, 7, 10, 30, 100]))
            for m in sizes:
                if spans * m > n:
                    continue
                var = variance(y, m)
                rows.append(f"{name},{kind},{m},{m / SAMPLE_RATE_HZ:.17g},{np.sqrt(var):.17g}")
    with open(OUT / "allan_reference.csv", "w") as f:
        f.write("# sample_rate_hz=%g; deviation in the unit of the series\n" % SAMPLE_RATE_HZ)
        f.write("series,kind,m,tau_s,deviation\n")
        f.write("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
