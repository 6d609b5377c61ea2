#!/usr/bin/python3
"""Reference for sphere_fit: the magnetometer of data/mpu6050/full-sphere-compass.csv fitted with
scipy.optimize.least_squares on the same model (b, lower-triangular M, |M (m - b)| = r with r the
mean distance of the samples from the centre of their bounding box), every sample a point.
Writes tests/reference/imu/sphere_fit_mag.csv (tolerances in tests/imu/test_sphere_fit.cpp:
1e-7 on the parameters): bias (3), then M's lower triangle row by row (6), then the fitted
residual RMS, and the relative spread (std / mean) of |m| before and after.

    /usr/bin/python3 scripts/reference/imu_sphere_fit_scipy.py
"""
import os

import numpy as np
from scipy.optimize import least_squares

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
here = os.path.join(root, "tests", "reference", "imu")
d = np.genfromtxt(os.path.join(root, "data", "mpu6050", "full-sphere-compass.csv"),
                  delimiter=",", names=True)
m = np.vstack([d["mag_x"], d["mag_y"], d["mag_z"]]).T
centre = (m.min(0) + m.max(0)) / 2
radius = np.linalg.norm(m - centre, axis=1).mean()


def corrected(p):
    b = p[:3]
    M = np.array([[p[3], 0, 0], [p[4], p[5], 0], [p[6], p[7], p[8]]])
    return (m - b) @ M.T


def residuals(p):
    return np.linalg.norm(corrected(p), axis=1) - radius


p0 = np.concatenate([centre, [1, 0, 1, 0, 0, 1]])
fit = least_squares(residuals, p0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
p = fit.x
before = np.linalg.norm(m, axis=1)
after = np.linalg.norm(corrected(p), axis=1)
rms = np.sqrt(np.mean(residuals(p) ** 2))
# std with n - 1, as the stats sink reports it
values = list(p) + [rms, before.std(ddof=1) / before.mean(), after.std(ddof=1) / after.mean()]
with open(os.path.join(here, "sphere_fit_mag.csv"), "w") as f:
    f.write("# bias x y z, M11 M21 M22 M31 M32 M33, rms, spread before, spread after\n")
    f.write(",".join(repr(float(v)) for v in values) + "\n")
print(values)
