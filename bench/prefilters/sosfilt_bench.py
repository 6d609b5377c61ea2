#!/usr/bin/python3
"""scipy.signal.sosfilt throughput on the benchmark's filter: butter(4, 5 Hz, fs=100 Hz).

Usage: /usr/bin/python3 sosfilt_bench.py [samples] [repetitions]
Prints one line: "sosfilt_samples_per_s <value>" (best of the repetitions, CPU time).
"""
import sys
import time

import numpy as np
from scipy import signal

n = int(sys.argv[1]) if len(sys.argv) > 1 else 1 << 24
reps = int(sys.argv[2]) if len(sys.argv) > 2 else 5
sos = signal.butter(4, 5.0, "lowpass", fs=100.0, output="sos")
x = np.random.default_rng(1).standard_normal(n)
best = float("inf")
for _ in range(reps):
    t0 = time.thread_time()
    y = signal.sosfilt(sos, x)
    best = min(best, time.thread_time() - t0)
print(f"sosfilt_samples_per_s {n / best:.6g}")
print(f"check {float(y[-1])!r}")
