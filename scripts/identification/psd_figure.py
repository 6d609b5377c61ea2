#!/usr/bin/python3
"""Amplitude spectral densities written by the psd sink, on one log-log figure.

    /usr/bin/python3 scripts/identification/psd_figure.py OUT.png PSD.csv [PSD.csv ...]

Each CSV (frequency_hz, psd, asd) is one curve, labelled by its file name; DC is left out.
Needs python3-matplotlib.
"""
import csv
import pathlib
import sys


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 5))
    for name in sys.argv[2:]:
        with open(name) as f:
            rows = [(float(r["frequency_hz"]), float(r["asd"])) for r in csv.DictReader(f)]
        rows = [r for r in rows if r[0] > 0]
        ax.loglog([r[0] for r in rows], [r[1] for r in rows], lw=0.8,
                  label=pathlib.Path(name).stem)
    ax.set(xlabel="frequency (Hz)", ylabel="amplitude spectral density (unit/sqrt(Hz))",
           title="Welch amplitude spectral density")
    ax.grid(True, which="both", lw=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(sys.argv[1], dpi=120)
    print(f"wrote {sys.argv[1]}")


if __name__ == "__main__":
    main()
