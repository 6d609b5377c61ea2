"""The simplest numpy overlapping Allan deviation at every octave cluster size (m = 1, 2, 4, ...
up to n / 4): phase by cumsum, second differences by slicing. Times itself (wall clock, after
loading the file) and prints 'seconds <t>' and one line 'm adev' per cluster size."""
import sys
import time

import numpy as np

y = np.fromfile(sys.argv[1], dtype="<f8")
rate = float(sys.argv[2])
t0 = time.perf_counter()
x = np.concatenate(([0.0], np.cumsum(y - y.mean())))
out = []
m = 1
while m <= len(y) // 4:
    d = x[2 * m:] - 2.0 * x[m:-m] + x[:-2 * m]
    out.append((m, np.sqrt(np.sum(d * d) / (2.0 * m * m * len(d)))))
    m *= 2
t = time.perf_counter() - t0
print("seconds", t)
for m, a in out:
    print(m, repr(a))
