#!/usr/bin/python3
"""Reference Welch power spectral densities for tests/spectral, by scipy.signal.welch.

The series: 5000 samples at 100 Hz of white noise (0.05), an AR(1) (phi 0.99, a slow term), a
3 Hz sine and a linear drift, drawn with numpy. For each configuration below,
scipy.signal.welch(x, fs=100, window, nperseg, noverlap, detrend, return_onesided=True,
scaling="density", average="mean").

Writes, under tests/reference/spectral/:
  welch_series.csv      one value per line
  welch_reference.csv   config,frequency_hz,psd

Run with Debian's Python: /usr/bin/python3 scripts/reference/spectral_welch_scipy.py
"""
import pathlib

import numpy as np
from scipy.signal import welch

OUT = pathlib.Path(__file__).resolve().parents[2] / "tests" / "reference" / "spectral"
FS = 100.0
# name: (window, nperseg, overlap fraction, detrend); noverlap = floor(fraction * nperseg)
CONFIGS = {
    "hann_256_half_constant": ("hann", 256, 0.5, "constant"),
    "hamming_200_quarter_linear": ("hamming", 200, 0.25, "linear"),
    "boxcar_128_none_none": ("boxcar", 128, 0.0, False),
    "blackman_511_threequarter_constant": ("blackman", 511, 0.75, "constant"),
}


def main():
    rng = np.random.default_rng(20261218)
    n = 5000
    ar = np.empty(n)
    ar[0] = 0.0
    for k in range(1, n):
        ar[k] = 0.99 * ar[k - 1] + 0.01 * rng.standard_normal()
    t = np.arange(n) / FS
    x = 0.05 * rng.standard_normal(n) + ar + 0.02 * np.sin(2 * np.pi * 3.0 * t) + 1e-3 * t + 0.7
    OUT.mkdir(parents=True, exist_ok=True)
    np.savetxt(OUT / "welch_series.csv", x, fmt="%.17g")
    rows = []
    for name, (window, nperseg, frac, detrend) in CONFIGS.items():
        f, p = welch(x, fs=FS, window=window, nperseg=nperseg, noverlap=int(frac * nperseg),
                     detrend=detrend, return_onesided=True, scaling="density", average="mean")
        rows += [f"{name},{fk:.17g},{pk:.17g}" for fk, pk in zip(f, p)]
    with open(OUT / "welch_reference.csv", "w") as fh:
        fh.write("config,frequency_hz,psd\n" + "\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
