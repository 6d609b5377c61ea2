#!/usr/bin/env python3
"""How close can the gyroscope alone carry gravity through roll-and-tilt-45-90?

    scripts/imu/gyro_floor.py OUTDIR

OUTDIR holds accel_calibration.toml (scripts/imu/run.sh OUTDIR writes it). Gravity's direction
at the first quiet instant is carried by the gyro alone and compared with the calibrated
accelerometer at every later quiet instant (|a| within 2 % of rest, |w| < 20 deg/s), as
graphs/imu/attitude.toml does, for three gyro calibrations:
  1. the offsets of static-10min only;
  2. those and per-axis scales from the two-turn recordings (720 deg over what each integrates);
  3. bias, scale and misalignment (12 parameters) fitted on roll-and-tilt itself: a floor that no
     calibration fitted on other recordings can go below.
Needs numpy and scipy (Debian: python3-numpy, python3-scipy); it takes a few seconds.
"""
import sys
import tomllib
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

DATA = Path(__file__).resolve().parents[2] / "data" / "mpu6050"
GYRO_OFFSET = np.array([4.54, 0.047, 1.122])  # deg/s, data/mpu6050/README.md
GYRO_SIGNS = np.array([-1.0, -1.0, 1.0])      # graphs/imu/axis_signs.toml
# What the turns integrate with the offsets removed (graphs/imu/README.md, section 6).
TURN_SCALES = np.array([720 / ((707.3 + 708.8) / 2), 720 / 727.5, 720 / 706.2])


def main(outdir):
    cal = tomllib.loads((Path(outdir) / "accel_calibration.toml").read_text())["axis_calibration"]
    d = np.genfromtxt(DATA / "roll-and-tilt-45-90.csv", delimiter=",", names=True)
    t = d["time_s"]
    raw_rate = np.column_stack([d[f"gyro_{a}_dps"] for a in "xyz"])
    accel = np.column_stack([d[f"accel_{a}_g"] for a in "xyz"])
    up = -((accel - np.array(cal["bias"])) @ np.array(cal["matrix"]).T)
    rate0 = np.radians((raw_rate - GYRO_OFFSET) * GYRO_SIGNS)
    rest = np.linalg.norm(up[0])
    quiet = np.flatnonzero((np.abs(np.linalg.norm(up, axis=1) / rest - 1) < 0.02)
                           & (np.degrees(np.linalg.norm(rate0, axis=1)) < 20))
    witness = up[quiet] / np.linalg.norm(up[quiet], axis=1, keepdims=True)
    dt = np.diff(t)

    def carried(rate):
        steps = Rotation.from_rotvec(-0.5 * (rate[:-1] + rate[1:]) * dt[:, None])
        g = witness[0]
        out = np.empty((len(t), 3))
        out[0] = g
        for k in range(len(t) - 1):
            g = steps[k].apply(g)
            out[k + 1] = g
        return out[quiet[1:]]

    def misfit(rate):
        c = np.sum(carried(rate) * witness[1:], axis=1)
        return np.sqrt(np.mean(np.degrees(np.arccos(np.clip(c, -1, 1))) ** 2))

    print(f"{len(quiet)} quiet instants")
    print(f"offsets only: {misfit(rate0):.3f} deg RMS")
    print(f"scales from the turns {np.round(TURN_SCALES, 4).tolist()}: "
          f"{misfit(rate0 * TURN_SCALES):.3f} deg RMS")

    def calibrated(p):
        return (rate0 - np.radians(p[9:])) @ (np.eye(3) + p[:9].reshape(3, 3)).T

    def residuals(p):
        return np.degrees(np.cross(carried(calibrated(p)), witness[1:])).ravel()

    fit = least_squares(residuals, np.zeros(12), diff_step=1e-4)
    print(f"bias, scale and misalignment fitted on this recording: {misfit(calibrated(fit.x)):.3f} "
          f"deg RMS (bias {np.round(fit.x[9:], 3).tolist()} deg/s)")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
