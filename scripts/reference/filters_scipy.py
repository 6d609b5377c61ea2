#!/usr/bin/python3
"""Reference vectors for the prefilter design and filtering library (sensorflow::dsp).

Every number comes from scipy.signal (the independent oracle); the C++ tests in tests/prefilters/
read the files this script writes to tests/reference/filters/ and never need Python.

Run from anywhere:  /usr/bin/python3 scripts/reference/filters_scipy.py
Numbers are written with 17 significant digits so that they round-trip exactly to doubles.
"""

import pathlib

import numpy as np
import scipy
from scipy import signal

OUT = pathlib.Path(__file__).resolve().parents[2] / "tests" / "reference" / "filters"


def fmt(value):
    return f"{float(value):.17g}"


def write_rows(name, header, rows):
    with open(OUT / name, "w") as f:
        f.write(f"# scipy {scipy.__version__}, numpy {np.__version__}\n")
        f.write(",".join(header) + "\n")
        for row in rows:
            f.write(",".join(v if isinstance(v, str) else fmt(v) for v in row) + "\n")


def write_sos(name, sos):
    write_rows(name, ["b0", "b1", "b2", "a0", "a1", "a2"], [list(s) for s in sos])


def iir_design_grid():
    """Butterworth and Chebyshev I, all four bands, orders 1..8, edges near 0 and near Nyquist."""
    families = [("butter", 0.0, 100.0), ("butter", 0.0, 1000.0),
                ("cheby1", 0.5, 100.0), ("cheby1", 1.0, 1000.0)]
    single_edges = [0.001, 0.05, 0.2, 0.49]  # as fractions of fs
    band_edges = [(0.001, 0.01), (0.05, 0.2), (0.02, 0.49)]
    rows = []
    for family, ripple, fs in families:
        for band in ("lowpass", "highpass", "bandpass", "bandstop"):
            edges = single_edges if band in ("lowpass", "highpass") else band_edges
            for edge in edges:
                if band in ("lowpass", "highpass"):
                    wn, f1, f2 = edge * fs, edge * fs, 0.0
                else:
                    wn, f1, f2 = [edge[0] * fs, edge[1] * fs], edge[0] * fs, edge[1] * fs
                for order in range(1, 9):
                    if family == "butter":
                        sos = signal.butter(order, wn, band, fs=fs, output="sos")
                    else:
                        sos = signal.cheby1(order, ripple, wn, band, fs=fs, output="sos")
                    for index, section in enumerate(sos):
                        rows.append([family, band, str(order), ripple, f1, f2, fs, str(index)]
                                    + list(section))
    write_rows("iir_designs.csv",
               ["family", "band", "order", "ripple_db", "f1_hz", "f2_hz", "fs_hz", "section",
                "b0", "b1", "b2", "a0", "a1", "a2"], rows)


def notch_designs():
    rows = []
    for w0, q, fs in [(50.0, 30.0, 1000.0), (60.0, 5.0, 1000.0), (10.0, 0.7, 100.0),
                      (49.0, 35.0, 100.0), (0.5, 2.0, 100.0)]:
        b, a = signal.iirnotch(w0, q, fs=fs)
        rows.append([w0, q, fs] + list(b) + list(a))
    write_rows("notch_designs.csv",
               ["w0_hz", "q", "fs_hz", "b0", "b1", "b2", "a0", "a1", "a2"], rows)


def firwin_designs():
    """One design per line; the taps follow the five parameter columns."""
    cases = [("hamming", 0.0, 31, 10.0, 100.0), ("hamming", 0.0, 32, 10.0, 100.0),
             ("hamming", 0.0, 61, 0.5, 1000.0), ("blackman", 0.0, 41, 120.0, 1000.0),
             ("blackman", 0.0, 8, 30.0, 100.0), ("kaiser", 5.0, 51, 20.0, 100.0),
             ("kaiser", 8.6, 101, 245.0, 1000.0), ("kaiser", 0.0, 16, 1.0, 10.0),
             ("hamming", 0.0, 1, 10.0, 100.0), ("hamming", 0.0, 3, 49.0, 100.0)]
    rows = []
    for window, beta, numtaps, cutoff, fs in cases:
        win = ("kaiser", beta) if window == "kaiser" else window
        taps = signal.firwin(numtaps, cutoff, window=win, fs=fs)
        rows.append([window, beta, str(numtaps), cutoff, fs] + list(taps))
    write_rows("firwin_designs.csv",
               ["window", "beta", "numtaps", "cutoff_hz", "fs_hz", "taps..."], rows)


def test_input(n=1000):
    """Offset + slow sine + white noise: the offset makes steady-state initial conditions matter."""
    rng = np.random.default_rng(20240601)
    k = np.arange(n)
    return 3.0 + 0.8 * np.sin(2 * np.pi * 0.013 * k) + 0.5 * rng.standard_normal(n)


def filtering_cases(x):
    """scipy's SOS plus sosfilt / sosfilt(zi = sosfilt_zi * x[0]) / sosfiltfilt outputs."""
    cases = {
        "butter_lp4": signal.butter(4, 5.0, "lowpass", fs=100.0, output="sos"),
        "butter_hp3": signal.butter(3, 2.0, "highpass", fs=100.0, output="sos"),
        "cheby1_bp6": signal.cheby1(6, 1.0, [40.0, 120.0], "bandpass", fs=1000.0, output="sos"),
        "cheby1_bs5": signal.cheby1(5, 0.5, [8.0, 15.0], "bandstop", fs=100.0, output="sos"),
        "butter_lp1": signal.butter(1, 20.0, "lowpass", fs=100.0, output="sos"),
    }
    for name, sos in cases.items():
        write_sos(f"filter_{name}_sos.csv", sos)
        plain = signal.sosfilt(sos, x)
        steady, _ = signal.sosfilt(sos, x, zi=signal.sosfilt_zi(sos) * x[0])
        zero_phase = signal.sosfiltfilt(sos, x)
        write_rows(f"filter_{name}_out.csv", ["sosfilt", "sosfilt_zi", "sosfiltfilt"],
                   zip(plain, steady, zero_phase))
    # Explicit padlen choices of sosfiltfilt: none at all, and a long one.
    sos = cases["butter_lp4"]
    write_rows("filtfilt_padlen.csv", ["padlen0", "padlen100"],
               zip(signal.sosfiltfilt(sos, x, padlen=0), signal.sosfiltfilt(sos, x, padlen=100)))


def fir_filtering(x):
    taps_hamming = signal.firwin(31, 10.0, fs=100.0)
    taps_kaiser = signal.firwin(64, 0.1, window=("kaiser", 6.0))
    taps_average = np.ones(10) / 10.0
    write_rows("fir_taps.csv", ["hamming31", "kaiser64", "average10"],
               zip(*[np.pad(t, (0, 64 - len(t))) for t in (taps_hamming, taps_kaiser,
                                                             taps_average)]))
    write_rows("fir_out.csv", ["hamming31", "kaiser64", "average10"],
               zip(signal.lfilter(taps_hamming, 1.0, x), signal.lfilter(taps_kaiser, 1.0, x),
                   signal.lfilter(taps_average, 1.0, x)))


def exponential_smoothing(x):
    tau, fs = 0.25, 100.0
    alpha = -np.expm1(-1.0 / (fs * tau))
    y = signal.lfilter([alpha], [1.0, alpha - 1.0], x)
    write_rows("exponential_smoothing.csv", ["tau_s", "fs_hz", "alpha"], [[tau, fs, alpha]])
    write_rows("exponential_smoothing_out.csv", ["lfilter"], zip(y))


def decimation(x):
    write_rows("decimate_iir_q4.csv", ["decimate"],
               zip(signal.decimate(x, 4, ftype="iir", zero_phase=False)))
    write_rows("decimate_iir_q3_n4.csv", ["decimate"],
               zip(signal.decimate(x, 3, n=4, ftype="iir", zero_phase=False)))
    write_rows("decimate_fir_q3.csv", ["decimate"],
               zip(signal.decimate(x, 3, ftype="fir", zero_phase=False)))
    write_rows("decimate_fir_q5.csv", ["decimate"],
               zip(signal.decimate(x, 5, ftype="fir", zero_phase=False)))


def frequency_responses():
    rows = []
    fs = 1000.0
    freqs = np.concatenate(([0.0], np.geomspace(0.1, 499.0, 40), [500.0]))
    sos = signal.cheby1(6, 1.0, [40.0, 120.0], "bandpass", fs=fs, output="sos")
    _, h = signal.sosfreqz(sos, worN=freqs, fs=fs)
    rows += [["cheby1_bp6", f, v.real, v.imag] for f, v in zip(freqs, h)]
    sos = signal.butter(4, 50.0, "lowpass", fs=fs, output="sos")
    _, h = signal.sosfreqz(sos, worN=freqs, fs=fs)
    rows += [["butter_lp4", f, v.real, v.imag] for f, v in zip(freqs, h)]
    taps = signal.firwin(31, 100.0, fs=fs)
    _, h = signal.freqz(taps, worN=freqs, fs=fs)
    rows += [["firwin31", f, v.real, v.imag] for f, v in zip(freqs, h)]
    write_rows("frequency_responses.csv", ["filter", "f_hz", "re", "im"], rows)


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    x = test_input()
    write_rows("input.csv", ["x"], zip(x))
    iir_design_grid()
    notch_designs()
    firwin_designs()
    filtering_cases(x)
    fir_filtering(x)
    exponential_smoothing(x)
    decimation(x)
    frequency_responses()


if __name__ == "__main__":
    main()
