#!/usr/bin/env python3
"""The gyro chain (graphs/gyro/correct.toml) on numpy arrays, compared with scipy and statsmodels.

    /usr/bin/python3 examples/python/gyro_chain.py [--quick] [--out FOLDER]

1. A recording as arrays: here the simulated gyro of the paper's step test, produced by
   sensorflow itself; a recording of your own would be loaded with numpy instead.
2. correct.toml runs on those arrays in place of its `gyro` source block, unchanged: low-pass,
   thermal correction, the paper's pseudo-model EKF, the adaptive EKF and a Kalman filter, with
   the calibration and noise models kept beside the graph. The streams come back as arrays and
   the metrics sinks' figures as a dict.
3. The same arrays through scipy.signal.sosfilt (the temperature low-pass, a Butterworth) and
   statsmodels' UnobservedComponents (the Kalman filter: a local level model), with the
   parameters read from the graph file: the largest differences are printed, and the script
   exits with status 1 if they exceed their tolerances.
4. A figure of the step, gyro_chain_python.png, in FOLDER (default sensorflow-out/python).
"""
import argparse
import pathlib
import sys
import tomllib

import numpy as np
import scipy.signal
import statsmodels.api as sm

import sensorflow as sf

REPO = pathlib.Path(__file__).resolve().parents[2]
GYRO = REPO / "graphs" / "gyro"
METRICS = ["raw_metrics", "lowpass_metrics", "thermal_metrics", "ekf_metrics",
           "adaptive_metrics", "kf_metrics"]


def record(quick):
    """The gyro's recording as arrays (what np.loadtxt or h5py would give for a real one)."""
    duration = "duration_s = 60.0\nstep_time_s = 30.0" if quick else ""
    sim = sf.Graph.from_toml(f'[blocks.gyro]\ntype = "gyro"\n{duration}\n')
    ports = ["rate", "temperature", "true_rate", "true_offset", "thermal_bias"]
    r = sim.run(outputs=[f"gyro.{p}" for p in ports])
    return {p: r[f"gyro.{p}"] for p in ports}, r.streams["gyro.rate"]["sample_rate_hz"]


def correct(arrays, rate_hz, quick, out):
    settings = {}
    if quick:  # metrics windows for a 60 s test, as scripts/gyro/run.sh --quick sets them
        for m in METRICS:
            settings.update({f"{m}.window_s": 5.0, f"{m}.transient_s": 5.0, f"{m}.lead_s": 5.0,
                             f"{m}.min_static_s": 10.0, f"{m}.step_window_s": 10.0})
    g = sf.Graph.load(GYRO / "correct.toml", set=settings, out_dir=out)
    return g.run(inputs={"gyro": arrays}, sample_rate_hz=rate_hz,
                 units={"gyro.rate": "deg/s", "gyro.temperature": "degC"},
                 outputs=["lp", "temperature_lp", "thermal", "ekf.signal", "adaptive.signal",
                          "thermal_unfiltered", "kf.signal"])


def compare_with_scipy(graph, arrays, rate_hz, r):
    lp = graph["blocks"]["temperature_lp"]
    sos = scipy.signal.butter(lp["order"], lp["cutoff_hz"], fs=rate_hz, output="sos")
    t = arrays["temperature"]
    # steady_state_start: the filter starts as if its input had always been the first sample
    expected, _ = scipy.signal.sosfilt(sos, t, zi=scipy.signal.sosfilt_zi(sos) * t[0])
    return np.max(np.abs(r["temperature_lp"] - expected)) / np.max(np.abs(expected))


def compare_with_statsmodels(graph, r):
    model = graph["blocks"]["kf"]["model"]
    q = model["signal"][0]["variance_per_step"]
    noise = model["noise"][0]["variance"]
    y = r["thermal_unfiltered"]
    level = sm.tsa.UnobservedComponents(y, level="llevel")
    # sensorflow's x0|0 = 0 with variance 1e6 (docs/models.md), predicted once: statsmodels' a1
    level.initialize_known(np.array([0.0]), np.array([[1e6 + q]]))
    # statsmodels freezes the gain once the covariance changes by less than 1e-19 per step
    # (ssm.tolerance): on this step that frozen gain is 3.5e-3 deg/s off the exact filter's
    # answer, so the comparison runs the exact recursion on both sides.
    level.ssm.tolerance = 0.0
    expected = level.filter([noise, q]).filtered_state[0]
    return np.max(np.abs(r["kf.signal"] - expected)) / np.max(np.abs(expected))


def figure(arrays, rate_hz, r, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = np.arange(len(arrays["rate"])) / rate_hz
    step = t[np.argmax(arrays["true_rate"] > 50)]
    window = (t > step - 5) & (t < step + 10)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(t[window], arrays["rate"][window], lw=0.5, color="0.7", label="measured")
    ax.plot(t[window], r["thermal"][window], lw=1, label="low-pass + thermal correction")
    ax.plot(t[window], r["ekf.signal"][window], lw=1.2, label="pseudo-model EKF (paper)")
    ax.plot(t[window], r["adaptive.signal"][window], lw=1.2, label="adaptive EKF")
    ax.plot(t[window], arrays["true_rate"][window], "k--", lw=1, label="true rate")
    ax.set(xlabel="time (s)", ylabel="rate (deg/s)", title="correct.toml on numpy arrays")
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = out / "gyro_chain_python.png"
    fig.savefig(path, dpi=110)
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a 60 s test instead of 35 min")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("sensorflow-out/python"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    graph = tomllib.loads((GYRO / "correct.toml").read_text())

    arrays, rate_hz = record(args.quick)
    r = correct(arrays, rate_hz, args.quick, args.out)
    print(f"{len(arrays['rate'])} samples at {rate_hz:g} Hz through correct.toml")
    print(f"{'chain':<10} {'noise std':>10} {'attenuation':>12} {'rise 10-90 %':>13} "
          f"{'RMS error at the step':>22}")
    for m in METRICS:
        f = {k.removeprefix(m + "."): v for k, v in r.figures.items() if k.startswith(m + ".")}
        print(f"{m.removesuffix('_metrics'):<10} {f['noise_std_estimate']:>10.4f} "
              f"{f['noise_attenuation_db']:>9.1f} dB {f['step1_rise_time_s']:>11.3f} s "
              f"{f['step1_rms_error']:>22.2f}")

    checks = [("temperature low-pass vs scipy.signal.sosfilt", compare_with_scipy(
                   graph, arrays, rate_hz, r), 1e-10),
              ("Kalman filter vs statsmodels UnobservedComponents",
               compare_with_statsmodels(graph, r), 1e-9)]
    failed = False
    for name, difference, tolerance in checks:
        ok = difference <= tolerance
        failed |= not ok
        print(f"{name}: largest difference {difference:.2e} of the signal "
              f"({'within' if ok else 'OVER'} {tolerance:g})")
    print("figure:", figure(arrays, rate_hz, r, args.out))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
