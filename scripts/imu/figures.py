#!/usr/bin/python3
"""Figures of the 3-axis IMU walk-through (graphs/imu/README.md).

Reads what the graphs wrote into one output folder and writes PNG figures beside them:

  attitude.png      roll, pitch and yaw over roll-and-tilt-45-90 for the complementary filter,
                    the EKF (with its +-3 sigma band) and the gyroscope alone, and the
                    accelerometer's own roll and pitch (attitude.csv of attitude.toml)
  magnetometer.png  the magnetometer's point cloud on full-sphere before and after the
                    calibration (two projections) and its norm over time (mag_corrected.csv of
                    magnetometer_check.toml, the raw data from data/mpu6050/)
  accelerometer.png |a| at rest in the four static recordings before and after the calibration
                    (accel_norm-RECORDING.csv of accelerometer_check.toml)
  heading.png       the yaw through roll-and-tilt-45-90 of the gyro alone and of both filters
                    with the magnetometer fused (heading.csv of heading.toml)

and prints the range of every plotted series, so that a run can be checked without looking at
the pictures. matplotlib (Debian's python3-matplotlib, Agg backend) and numpy, as
scripts/gyro/figures.py.

  /usr/bin/python3 scripts/imu/figures.py OUTDIR
"""

import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


def read(path):
    if not os.path.exists(path):
        sys.exit(f"figures.py: {path} is missing (run the graphs of graphs/imu/README.md first)")
    return np.genfromtxt(path, delimiter=",", names=True)


def report(name, values):
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    print(f"{name}: {values.min():.6g} .. {values.max():.6g} ({values.size} values)")


def attitude(out):
    d = read(os.path.join(out, "attitude.csv"))
    t = d["time_s"] - d["time_s"][0]
    ax, ay, az = d["accel_x"], d["accel_y"], d["accel_z"]
    accel_roll = np.degrees(np.arctan2(ay, az))
    accel_pitch = np.degrees(np.arctan2(-ax, np.hypot(ay, az)))
    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    for i, (angle, accel) in enumerate([("roll", accel_roll), ("pitch", accel_pitch),
                                        ("yaw", None)]):
        a = axes[i]
        if accel is not None:
            a.plot(t, accel, color="0.75", lw=0.8, label="accelerometer")
            report(f"accelerometer {angle}", accel)
        a.plot(t, d[f"gyro_only_{angle}"], lw=0.8, label="gyro alone")
        a.plot(t, d[f"filter_{angle}"], lw=0.8, label="complementary")
        ekf = d[f"ekf_{angle}"]
        std = d[f"ekf_std_{angle}"]
        a.plot(t, ekf, lw=0.8, label="EKF")
        a.fill_between(t, ekf - 3 * std, ekf + 3 * std, alpha=0.2, color="C2")
        for name in ("gyro_only", "filter", "ekf"):
            report(f"{name} {angle}", d[f"{name}_{angle}"])
        a.set_ylabel(f"{angle} (deg)")
        a.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle("MPU6050 roll-and-tilt-45-90: attitude")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "attitude.png"), dpi=110)


def magnetometer(out):
    raw = read(os.path.join(ROOT, "data", "mpu6050", "full-sphere-compass.csv"))
    cor = read(os.path.join(out, "mag_corrected.csv"))
    m0 = np.vstack([raw["mag_x"], raw["mag_y"], raw["mag_z"]]).T
    m1 = np.vstack([cor["mag_x"], cor["mag_y"], cor["mag_z"]]).T
    n0, n1 = np.linalg.norm(m0, axis=1), np.linalg.norm(m1, axis=1)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    for a, (i, j) in zip(axes[:2], [(0, 1), (0, 2)]):
        a.plot(m0[:, i], m0[:, j], ".", ms=1, alpha=0.4, label="raw")
        a.plot(m1[:, i], m1[:, j], ".", ms=1, alpha=0.4, label="calibrated")
        a.set_aspect("equal")
        a.set_xlabel(f"m_{'xyz'[i]} (gauss)")
        a.set_ylabel(f"m_{'xyz'[j]} (gauss)")
        a.grid(alpha=0.3)
    axes[0].legend(markerscale=8, fontsize=8)
    t = cor["time_s"] - cor["time_s"][0]
    axes[2].plot(t, n0, lw=0.6, label=f"raw: spread {n0.std(ddof=1) / n0.mean():.1%}")
    axes[2].plot(t, n1, lw=0.6, label=f"calibrated: spread {n1.std(ddof=1) / n1.mean():.2%}")
    axes[2].set_xlabel("time (s)")
    axes[2].set_ylabel("|m| (gauss)")
    axes[2].legend(fontsize=8)
    axes[2].grid(alpha=0.3)
    report("raw |m|", n0)
    report("calibrated |m|", n1)
    fig.suptitle("HMC5883L on full-sphere: hard and soft iron removed")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "magnetometer.png"), dpi=110)


STATIC = ["static-x-forward-z-up", "static-x-up-z-forward", "static-y-down-z-forward",
          "static-10min"]


def second_means(t, v):
    """Means over whole seconds (the raw samples' noise, 0.005 g, would hide the offsets)."""
    k = np.floor(t).astype(int)
    ok = np.isfinite(v)
    counts = np.bincount(k[ok])
    sums = np.bincount(k[ok], weights=v[ok])
    seconds = np.flatnonzero(counts)
    return seconds + 0.5, sums[seconds] / counts[seconds]


def accelerometer(out):
    fig, a = plt.subplots(figsize=(10, 4.5))
    a.axhspan(0.995, 1.005, color="0.9", label="1 g +- 0.5 %")
    for i, name in enumerate(STATIC):
        d = read(os.path.join(out, f"accel_norm-{name}.csv"))
        t = d["time_s"] - d["time_s"][0]
        a.plot(*second_means(t, d["raw"]), "--", lw=0.9, color=f"C{i}", alpha=0.6)
        a.plot(*second_means(t, d["calibrated"]), lw=1.2, color=f"C{i}",
               label=f"{name}: {np.nanmean(d['raw']):.4f} -> {np.nanmean(d['calibrated']):.4f} g")
        report(f"{name} raw |a|", d["raw"])
        report(f"{name} calibrated |a|", d["calibrated"])
    a.set_xlim(0, 140)
    a.set_xlabel("time (s; static-10min goes on to 655 s)")
    a.set_ylabel("|a|, 1 s means (g)")
    a.legend(fontsize=8, loc="center right",
             title="dashed: raw; solid: calibrated (fitted on five other recordings)",
             title_fontsize=8)
    a.grid(alpha=0.3)
    fig.suptitle("MPU6050 accelerometer at rest: |a| before and after calibration")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "accelerometer.png"), dpi=110)


def heading(out):
    d = read(os.path.join(out, "heading.csv"))
    t = d["time_s"] - d["time_s"][0]
    fig, a = plt.subplots(figsize=(10, 4.2))
    for name, label in (("gyro_only", "gyro alone"), ("filter", "complementary + field"),
                        ("ekf", "EKF + field")):
        # Yaw is undefined at pitch +-90 deg: shown only where |pitch| < 60 deg.
        level = np.abs(d[f"{name}_pitch"]) < 60
        yaw = np.full(t.size, np.nan)
        yaw[level] = np.degrees(np.unwrap(np.radians(d[f"{name}_yaw"][level])))
        change = yaw[level][-1] - yaw[level][0]
        a.plot(t, yaw, lw=0.8, label=f"{label}: ends {change:+.1f} deg from its start")
        report(f"{name} yaw", yaw)
    a.set_xlabel("time (s)")
    a.set_ylabel("yaw from magnetic north (deg)")
    a.set_title("where |pitch| < 60 deg (yaw is undefined at +-90)", fontsize=9)
    a.legend(fontsize=8)
    a.grid(alpha=0.3)
    fig.suptitle("MPU6050 roll-and-tilt-45-90: heading with the magnetometer fused")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "heading.png"), dpi=110)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("outdir")
    args = parser.parse_args()
    attitude(args.outdir)
    magnetometer(args.outdir)
    accelerometer(args.outdir)
    heading(args.outdir)
    print("wrote", os.path.join(args.outdir, "attitude.png"),
          "magnetometer.png, accelerometer.png and heading.png")


if __name__ == "__main__":
    main()
