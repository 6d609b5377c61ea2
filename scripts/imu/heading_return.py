#!/usr/bin/env python3
"""Does roll-and-tilt-45-90 end at the heading it started from? Two independent witnesses.

    scripts/imu/heading_return.py OUTDIR

OUTDIR holds accel_calibration.toml and mag_calibration.toml (scripts/imu/run.sh OUTDIR writes
them). Prints:
  1. the rotation that takes the calibrated magnetometer into the accelerometer's axes, fitted on
     full-sphere from the constant angle between the field and gravity at its quiet instants
     (the dip-angle constraint), and that angle;
  2. the heading (tilt-compensated magnetometer; yaw from magnetic north, counter-clockwise, as
     the attitude blocks give it) at the first and last sample of roll-and-tilt, with and without
     that rotation;
  3. the heading change the gyroscope alone carries from the first sample to the last (offsets of
     static-10min removed, the signs of axis_signs.toml).
Needs numpy and scipy (Debian: python3-numpy, python3-scipy).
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


def calibration(path):
    c = tomllib.loads(Path(path).read_text())["axis_calibration"]
    return np.array(c["bias"]), np.array(c["matrix"])


def load(name, columns):
    d = np.genfromtxt(DATA / f"{name}.csv", delimiter=",", names=True)
    return d["time_s"], np.column_stack([d[c] for c in columns])


def recording(name, accel_cal, mag_cal):
    t, imu = load(name, ["gyro_x_dps", "gyro_y_dps", "gyro_z_dps",
                         "accel_x_g", "accel_y_g", "accel_z_g"])
    up = -((imu[:, 3:] - accel_cal[0]) @ accel_cal[1].T)  # specific force: +1 g up
    rate = np.radians((imu[:, :3] - GYRO_OFFSET) * GYRO_SIGNS)
    tm, mag = load(f"{name}-compass", ["mag_x", "mag_y", "mag_z"])
    mag = (mag - mag_cal[0]) @ mag_cal[1].T
    mag = np.column_stack([np.interp(t, tm, mag[:, k]) for k in range(3)])
    near = np.minimum(np.abs(tm[np.clip(np.searchsorted(tm, t), 0, len(tm) - 1)] - t),
                      np.abs(tm[np.clip(np.searchsorted(tm, t) - 1, 0, len(tm) - 1)] - t))
    quiet = ((np.abs(np.linalg.norm(up, axis=1) - 1) < 0.02)
             & (np.degrees(np.linalg.norm(rate, axis=1)) < 20) & (near < 0.01))
    return t, up, rate, mag, quiet


def unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def heading_deg(up, mag):
    """Yaw of body x from magnetic north, counter-clockwise about up, as the attitude blocks
    report it (ENU world from up and the field)."""
    east = unit(np.cross(mag, up))
    north = np.cross(unit(up), east)
    return np.degrees(np.arctan2(-east[..., 0], north[..., 0]))


def wrap(deg):
    return (deg + 180) % 360 - 180


def main(outdir):
    accel_cal = calibration(Path(outdir) / "accel_calibration.toml")
    mag_cal = calibration(Path(outdir) / "mag_calibration.toml")

    _, up, _, mag, quiet = recording("full-sphere", accel_cal, mag_cal)
    f, m = unit(up[quiet]), unit(mag[quiet])

    def residuals(p):
        return np.sum(f * Rotation.from_rotvec(p[:3]).apply(m), axis=1) - p[3]

    fit = least_squares(residuals, [0, 0, 0, np.mean(np.sum(f * m, axis=1))])
    spread_before = np.std(np.sum(f * m, axis=1))
    align = Rotation.from_rotvec(fit.x[:3])
    print(f"full-sphere: {quiet.sum()} quiet instants; field-gravity angle "
          f"{np.degrees(np.arccos(fit.x[3])):.2f} deg (dip {np.degrees(np.arcsin(-fit.x[3])):.2f}); "
          f"its cosine's spread {spread_before:.4f} -> {np.std(fit.fun):.4f} with the magnetometer "
          f"rotated by {np.degrees(np.linalg.norm(fit.x[:3])):.2f} deg "
          f"(rotation vector {np.round(np.degrees(fit.x[:3]), 2).tolist()} deg)")

    t, up, rate, mag, _ = recording("roll-and-tilt-45-90", accel_cal, mag_cal)
    for label, m in (("as calibrated", mag), ("rotated into the accelerometer's axes",
                                              align.apply(mag))):
        start, end = heading_deg(up[0], m[0]), heading_deg(up[-1], m[-1])
        print(f"roll-and-tilt, magnetometer {label}: heading {start:.1f} deg at the start, "
              f"{end:.1f} at the end: {wrap(end - start):+.1f} deg")

    # The gyro alone, from the first sample's attitude (accelerometer + rotated magnetometer).
    first = unit(up[0])
    east = unit(np.cross(align.apply(mag[0]), first))
    attitude = Rotation.from_matrix(np.vstack([east, np.cross(first, east), first]))
    for k in range(len(t) - 1):
        attitude = attitude * Rotation.from_rotvec(0.5 * (rate[k] + rate[k + 1]) * (t[k + 1] - t[k]))
    x = attitude.apply([1.0, 0.0, 0.0])
    start = heading_deg(up[0], align.apply(mag[0]))
    end = np.degrees(np.arctan2(-x[0], x[1]))
    print(f"roll-and-tilt, gyro alone: heading {start:.1f} deg at the start, {end:.1f} at the end: "
          f"{wrap(end - start):+.1f} deg")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
