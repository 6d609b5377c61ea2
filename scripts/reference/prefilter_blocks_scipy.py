#!/usr/bin/python3
"""Reference outputs of the prefilter BLOCKS (tests/prefilters_blocks), from scipy.signal.

Writes tests/reference/prefilter_blocks/: input.csv (one column x, fs = 100 Hz) and, per case,
<case>.csv with scipy's output for the block configuration of the same name in
tests/prefilters_blocks/prefilter_blocks_test.cpp. Run with Debian's python3 (it has scipy):
    /usr/bin/python3 scripts/reference/prefilter_blocks_scipy.py
"""
import os

import numpy as np
import scipy
from scipy import signal

OUT = os.path.join(os.path.dirname(__file__), "..", "..", "tests", "reference", "prefilter_blocks")
FS = 100.0


def write(name, header, values):
    with open(os.path.join(OUT, name), "w") as f:
        f.write(f"# scipy {scipy.__version__}, numpy {np.__version__}\n")
        f.write(header + "\n")
        for v in values:
            f.write(repr(float(v)) + "\n")


def main():
    os.makedirs(OUT, exist_ok=True)
    rng = np.random.default_rng(20240917)
    k = np.arange(1500)
    # offset (makes the steady-state start matter) + slow sine + 12 Hz tone + noise
    x = 3.0 + 0.8 * np.sin(2 * np.pi * 0.013 * k) + 0.3 * np.sin(2 * np.pi * 0.12 * k) \
        + 0.5 * rng.standard_normal(k.size)
    write("input.csv", "x", x)

    def sos_cases(name, sos):
        write(f"{name}.csv", "y", signal.sosfilt(sos, x))
        write(f"{name}_steady.csv", "y", signal.sosfilt(sos, x, zi=signal.sosfilt_zi(sos) * x[0])[0])
        write(f"{name}_zero_phase.csv", "y", signal.sosfiltfilt(sos, x))

    sos_cases("butter_lp4", signal.butter(4, 5.0, "lowpass", fs=FS, output="sos"))
    sos_cases("butter_hp3", signal.butter(3, 2.0, "highpass", fs=FS, output="sos"))
    sos_cases("butter_bp2", signal.butter(2, [5.0, 15.0], "bandpass", fs=FS, output="sos"))
    sos_cases("butter_bs8", signal.butter(8, [8.0, 15.0], "bandstop", fs=FS, output="sos"))
    sos_cases("cheby1_lp5", signal.cheby1(5, 1.0, 10.0, "lowpass", fs=FS, output="sos"))
    sos_cases("cheby1_hp2", signal.cheby1(2, 0.5, 3.0, "highpass", fs=FS, output="sos"))
    sos_cases("cheby1_bp4", signal.cheby1(4, 0.5, [5.0, 20.0], "bandpass", fs=FS, output="sos"))
    sos_cases("cheby1_bs3", signal.cheby1(3, 2.0, [10.0, 14.0], "bandstop", fs=FS, output="sos"))
    b, a = signal.iirnotch(12.0, 5.0, fs=FS)
    sos_cases("notch12", signal.tf2sos(b, a))
    tau = 0.25
    alpha = -np.expm1(-1.0 / (FS * tau))
    sos_cases("exp_smoothing", np.array([[alpha, 0.0, 0.0, 1.0, alpha - 1.0, 0.0]]))

    def fir_cases(name, taps):
        write(f"{name}.csv", "y", signal.lfilter(taps, 1.0, x))
        zi = signal.lfilter_zi(taps, 1.0) * x[0]
        write(f"{name}_steady.csv", "y", signal.lfilter(taps, 1.0, x, zi=zi)[0])

    fir_cases("fir_hamming31", signal.firwin(31, 10.0, fs=FS))
    fir_cases("fir_blackman41", signal.firwin(41, 8.0, window="blackman", fs=FS))
    fir_cases("fir_kaiser64", signal.firwin(64, 5.0, window=("kaiser", 6.0), fs=FS))
    fir_cases("moving_average10", np.ones(10) / 10.0)

    write("decimate_iir_q4.csv", "y", signal.decimate(x, 4, ftype="iir", zero_phase=False))
    write("decimate_iir_q3_n4.csv", "y", signal.decimate(x, 3, n=4, ftype="iir", zero_phase=False))
    write("decimate_fir_q3.csv", "y", signal.decimate(x, 3, ftype="fir", zero_phase=False))
    write("decimate_fir_q5_n30.csv", "y", signal.decimate(x, 5, n=30, ftype="fir", zero_phase=False))

    # Frequency responses of two blocks at a few frequencies: |H|, angle(H).
    f = np.array([0.5, 2.0, 5.0, 10.0, 12.0, 30.0, 49.0])
    _, h = signal.sosfreqz(signal.butter(4, 5.0, "lowpass", fs=FS, output="sos"), worN=f, fs=FS)
    _, g = signal.freqz(signal.firwin(31, 10.0, fs=FS), worN=f, fs=FS)
    with open(os.path.join(OUT, "responses.csv"), "w") as out:
        out.write(f"# scipy {scipy.__version__}\nf_hz,butter_re,butter_im,fir_re,fir_im\n")
        for fi, hi, gi in zip(f, h, g):
            out.write(f"{fi!r},{hi.real!r},{hi.imag!r},{gi.real!r},{gi.imag!r}\n")


if __name__ == "__main__":
    main()
