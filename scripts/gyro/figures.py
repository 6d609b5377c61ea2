#!/usr/bin/python3
"""Figures and the metrics table of the gyro correction chain (graphs/gyro/README.md).

Reads what the graphs wrote into one output folder and writes PNG and SVG figures beside them:

  correction.png   raw, corrected and true rate over the whole test, the corrected rate's +-1 sigma
                   band, a zoom on the step and the error against the truth (the paper's fig. 5)
  offset.png       the estimated offset (thermal calibration b(T), plus the EKF's offset state)
                   against the simulator's true offset, and their difference
  allan.png        the Allan deviation with its confidence band, the fitted noise terms one by one
                   and their sum
  beyond.png       the step and 20 s at rest for the paper's EKF and what goes beyond it: the
                   adaptive EKF, the Kalman filter with a signal model and its RTS smoother
                   (needs gyro_smoothed.csv from graphs/gyro/smooth.toml)
  tradeoff.png     (--tradeoff FILE) static noise attenuation against the step's rise time, for the
                   EKF's (measurement_variance, signal_variance_per_step) grid and for the low-pass
                   alone at several cut-offs

and prints the metrics table (raw / low-pass / temperature-corrected / paper EKF / adaptive EKF /
Kalman filter / RTS smoother) from the metrics sinks' JSON files, and the range of every plotted series, so that a run can be checked without
looking at the pictures.

matplotlib (Debian's python3-matplotlib, Agg backend: no display needed) because the data are
plain CSV and JSON files and a user adapts a figure by editing this script; numpy reads the CSV.

  /usr/bin/python3 scripts/gyro/figures.py OUTDIR [--tradeoff OUTDIR/tradeoff.csv]
  /usr/bin/python3 scripts/gyro/figures.py OUTDIR --table-only
"""

import argparse
import csv
import json
import math
import re
import sys
import tomllib
from pathlib import Path

CHAINS = [  # metrics sink (JSON file stem), its label in the table, whether the table needs it
    ("raw_metrics", "raw", True),
    ("lowpass_metrics", "low-pass", True),
    ("thermal_metrics", "temperature-corrected", True),
    ("ekf_metrics", "EKF", True),
    ("adaptive_metrics", "adaptive EKF", False),
    ("kf_metrics", "Kalman filter", False),
    ("smoother_metrics", "RTS smoother", False),
]


def fail(message):
    print(f"figures.py: {message}", file=sys.stderr)
    sys.exit(1)


def static_rms(m):
    """RMS error over the static windows: their mean errors and the spread about them."""
    return math.hypot(m["drift_rms_estimate"], m["noise_std_estimate"])


def step_figure(m, key):
    steps = m.get("step_responses") or []
    value = steps[0].get(key) if steps else None
    return float("nan") if value is None else value


def metrics_table(out):
    """Prints one row per metrics sink; returns {label: row dict}."""
    rows = {}
    for stem, label, needed in CHAINS:
        path = out / f"{stem}.json"
        if not path.exists():
            if not needed:
                continue
            fail(f"{path} is missing: run graphs/gyro/correct.toml with --out {out}")
        m = json.loads(path.read_text())
        rows[label] = {
            "rms_error": m["rms_error"],
            "static_rms_error": static_rms(m),
            "residual_bias": m["drift_rms_estimate"],
            "max_window_bias": m["max_abs_window_mean_error"],
            "noise_std": m["noise_std_estimate"],
            "attenuation_db": m["noise_attenuation_db"],
            "rise_time_s": step_figure(m, "rise_time_s"),
            "settling_time_s": step_figure(m, "settling_time_s"),
            "step_rms_error": step_figure(m, "rms_error"),
        }
    ekf_json = json.loads((out / "ekf_metrics.json").read_text())
    print(f"metrics against the true rate (deg/s; static windows of {ekf_json['window_s']:g} s; "
          f"step rms: within {ekf_json.get('step_error_s', float('nan')):g} s of the step):")
    header = (f"{'':>22} {'rms error':>10} {'static rms':>10} {'resid. bias':>11} "
              f"{'max bias':>9} {'noise std':>9} {'atten. dB':>9} {'rise s':>7} {'settle s':>8} "
              f"{'step rms':>8}")
    print(header)
    for label, r in rows.items():
        print(f"{label:>22} {r['rms_error']:10.4f} {r['static_rms_error']:10.5f} "
              f"{r['residual_bias']:11.5f} {r['max_window_bias']:9.5f} {r['noise_std']:9.5f} "
              f"{r['attenuation_db']:9.2f} {r['rise_time_s']:7.3f} {r['settling_time_s']:8.3f} "
              f"{r['step_rms_error']:8.3f}")
    raw, ekf = rows["raw"], rows["EKF"]
    print(f"static rms error, raw / EKF: {raw['static_rms_error'] / ekf['static_rms_error']:.1f}; "
          f"over every sample (step included): {raw['rms_error'] / ekf['rms_error']:.2f}")
    if "adaptive EKF" in rows:
        a = rows["adaptive EKF"]
        print(f"adaptive EKF against the paper's EKF: attenuation {a['attenuation_db']:.2f} dB "
              f"against {ekf['attenuation_db']:.2f} dB, rise time "
              f"{ekf['rise_time_s'] / a['rise_time_s']:.1f} times shorter")
    if "RTS smoother" in rows and "Kalman filter" in rows:
        sm, kf = rows["RTS smoother"], rows["Kalman filter"]
        print(f"RTS smoother against its filter: step rms error {sm['step_rms_error']:.3f} "
              f"against {kf['step_rms_error']:.3f} deg/s (paper EKF {ekf['step_rms_error']:.3f}), "
              f"attenuation {sm['attenuation_db']:.2f} against {kf['attenuation_db']:.2f} dB")
    return rows


def read_csv(path):
    """Columns of a CSV file with a header, as numpy arrays."""
    import numpy as np
    if not path.exists():
        fail(f"{path} is missing")
    with path.open() as f:
        names = next(csv.reader(f))
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[0] == 0:
        fail(f"{path} has no rows")
    return {name: data[:, i] for i, name in enumerate(names)}


def report_range(what, values):
    import numpy as np
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        print(f"  {what}: no finite value")
    else:
        print(f"  {what}: {finite.min():.6g} .. {finite.max():.6g} (mean {finite.mean():.6g})")


def save(fig, out, stem):
    written = []
    for ext in ("png", "svg"):
        path = out / f"{stem}.{ext}"
        fig.savefig(path, dpi=120)
        written.append(str(path))
    print("wrote " + ", ".join(written))


def thinned(n, limit=20000):
    """Every how many-th sample to draw so that a line has at most `limit` points."""
    return max(1, n // limit)


def step_index(true_rate):
    import numpy as np
    jumps = np.nonzero(np.diff(true_rate) != 0)[0]
    return int(jumps[0]) + 1 if jumps.size else None


def correction_figure(out, d, plt):
    import numpy as np
    t = d["time_s"]
    n = t.size
    k = step_index(d["true_rate"])
    print(f"gyro_corrected.csv: {n} samples, {t[0]:g} .. {t[-1]:g} s"
          + (f", step at {t[k]:g} s" if k is not None else ", no step"))
    for name in ("raw", "lowpassed", "temperature_corrected", "corrected", "corrected_std",
                 "true_rate"):
        report_range(name, d[name])
    err_raw = d["raw"] - d["true_rate"]
    err_cor = d["corrected"] - d["true_rate"]
    report_range("raw - true_rate", err_raw)
    report_range("corrected - true_rate", err_cor)

    fig, axes = plt.subplots(4, 1, figsize=(9, 13))
    s = thinned(n)
    fs = 1.0 / np.median(np.diff(t)) if n > 1 else 1.0
    ax = axes[0]
    ax.plot(t[::s], d["raw"][::s], color="0.6", lw=0.6, label="raw")
    ax.plot(t[::s], d["corrected"][::s], color="k", lw=0.9, label="corrected (EKF)")
    ax.plot(t[::s], d["true_rate"][::s], "r--", lw=0.9, label="true rate")
    ax.set(xlabel="time (s)", ylabel="rate (deg/s)", title="Correction of the gyro signal")
    ax.legend(loc="upper left")

    def zoom(ax, lo, hi, title, legend, inputs):
        zt = t[lo:hi]
        ax.fill_between(zt, d["corrected"][lo:hi] - d["corrected_std"][lo:hi],
                        d["corrected"][lo:hi] + d["corrected_std"][lo:hi], color="tab:blue",
                        alpha=0.35, lw=0, label="corrected +- 1 sigma")
        for name, color, label in inputs:
            ax.plot(zt, d[name][lo:hi], color=color, lw=0.7, label=label)
        ax.plot(zt, d["corrected"][lo:hi], color="k", lw=1.0, label="corrected (EKF)")
        ax.plot(zt, d["true_rate"][lo:hi], "r--", lw=0.9, label="true rate")
        ax.set(xlabel="time (s)", ylabel="rate (deg/s)", title=title)
        ax.legend(loc=legend, fontsize=8, ncol=2)

    # 20 s at rest, just before the step (or at the end of a recording without one).
    end = k if k is not None else n
    start = max(0, end - int(20 * fs))
    above = float(np.mean(err_raw[start:end]))
    zoom(axes[1], start, end,
         f"Before the step (the raw rate, {above:.3g} deg/s above the truth, is off the scale)",
         "upper right",
         [("temperature_corrected", "tab:green", "low-pass + temperature correction")])
    if k is not None:
        zoom(axes[2], max(0, k - int(2 * fs)), min(n, k + int(6 * fs)), "Zoom on the step",
             "lower right", [("raw", "0.6", "raw"), ("lowpassed", "tab:green", "low-pass")])
    else:
        axes[2].text(0.5, 0.5, "no step in this recording", ha="center",
                     transform=axes[2].transAxes)
        axes[2].set_axis_off()

    ax = axes[3]
    ax.plot(t[::s], err_raw[::s], color="0.6", lw=0.6, label="raw - true")
    ax.plot(t[::s], (d["temperature_corrected"] - d["true_rate"])[::s], color="tab:green",
            lw=0.6, label="low-pass + temperature correction - true")
    ax.plot(t[::s], err_cor[::s], color="k", lw=0.6, label="corrected (EKF) - true")
    ax.axhline(0, color="r", lw=0.6)
    top = np.percentile(np.abs(err_raw), 99.5)
    ax.set_ylim(-0.1 * top - 0.05, 1.1 * top)
    ax.set(xlabel="time (s)", ylabel="error (deg/s)",
           title="Error against the truth (the step's transient is off the scale)")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    save(fig, out, "correction")
    plt.close(fig)


def beyond_figure(out, d, smoothed, plt):
    """The paper's EKF against the adaptive EKF, the Kalman filter and its smoother."""
    import numpy as np
    t = d["time_s"]
    n = t.size
    if smoothed["smoothed"].size != n:
        fail(f"gyro_smoothed.csv has {smoothed['smoothed'].size} rows, gyro_corrected.csv {n}")
    k = step_index(d["true_rate"])
    for name in ("adaptive", "kalman"):
        report_range(name, d[name])
    report_range("smoothed", smoothed["smoothed"])
    fs = 1.0 / np.median(np.diff(t)) if n > 1 else 1.0
    series = [("corrected", "k", "paper EKF"), ("adaptive", "tab:orange", "adaptive EKF"),
              ("kalman", "tab:purple", "Kalman filter"), ("smoothed", "tab:cyan", "RTS smoother")]
    values = dict(d)
    values["smoothed"] = smoothed["smoothed"]
    fig, axes = plt.subplots(2, 1, figsize=(9, 8))
    # At rest: 20 s ending 10 s before the step, where the smoother is not yet anticipating it
    # (the metrics' lead_s).
    end = max(1, k - int(10 * fs)) if k is not None else n
    panels = [(axes[0], max(0, end - int(20 * fs)), end,
               "20 s at rest, until 10 s before the step")]
    if k is not None:
        panels.append((axes[1], max(0, k - int(2 * fs)), min(n, k + int(3 * fs)),
                       "The step: the smoother centres its answer on it, the adaptive EKF "
                       "follows at the prefilter's speed"))
    else:
        axes[1].set_axis_off()
    for ax, lo, hi, title in panels:
        zt = t[lo:hi]
        for name, color, label in series:
            ax.plot(zt, values[name][lo:hi], color=color, lw=0.9, label=label)
        ax.plot(zt, d["true_rate"][lo:hi], "r--", lw=0.9, label="true rate")
        ax.set(xlabel="time (s)", ylabel="rate (deg/s)", title=title)
        ax.legend(loc="lower right" if ax is axes[1] else "upper right", fontsize=8, ncol=2)
    fig.tight_layout()
    save(fig, out, "beyond")
    plt.close(fig)


def polynomial(coefficients, x):
    y = 0.0 * x
    for c in reversed(coefficients):
        y = y * x + c
    return y


def offset_figure(out, d, calibration, plt):
    import numpy as np
    t = d["time_s"]
    cal = tomllib.loads(calibration.read_text())["temperature_calibration"]
    x = d["temperature"] - cal["t_ref_degc"]
    b = polynomial(cal["offset"], x)
    k = polynomial(cal.get("sensitivity", [1.0]), x)
    estimate = b + k * d["estimated_offset"]
    truth = d["true_offset"]
    print(f"offset (calibration {calibration.name}):")
    report_range("true_offset", truth)
    report_range("calibration b(T)", b)
    report_range("b(T) + k(T) EKF offset", estimate)
    report_range("b(T) - true_offset", b - truth)

    peak = int(np.argmax(np.abs(estimate - truth)))
    print(f"  largest |estimate - true_offset|: {abs(estimate[peak] - truth[peak]):.6g} at "
          f"{t[peak]:g} s")

    def clip(ax, *series):
        # The offset's own range; the step's transient in the EKF's offset state is off the scale.
        lo = min(np.percentile(x, 0.5) for x in series)
        hi = max(np.percentile(x, 99.5) for x in series)
        pad = 0.15 * (hi - lo) + 1e-3
        ax.set_ylim(lo - pad, hi + pad)

    fig, axes = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    s = thinned(t.size)
    ax = axes[0]
    ax.plot(t[::s], estimate[::s], color="tab:blue", lw=0.5,
            label="estimated: b(T) + k(T) x EKF offset")
    ax.plot(t[::s], b[::s], color="k", lw=1.0, label="thermal calibration b(T)")
    ax.plot(t[::s], truth[::s], "r--", lw=1.0, label="true offset")
    clip(ax, truth, b)
    ax.set(ylabel="offset (deg/s)", title="Estimated and true offset")
    ax.legend(loc="lower right")
    ax = axes[1]
    ax.plot(t[::s], (estimate - truth)[::s], color="tab:blue", lw=0.5,
            label="with the EKF's offset state")
    ax.plot(t[::s], (b - truth)[::s], color="k", lw=1.0, label="calibration alone")
    ax.axhline(0, color="r", lw=0.6)
    clip(ax, b - truth, estimate - truth)
    ax.set(xlabel="time (s)", ylabel="estimate - truth (deg/s)",
           title=f"Offset error (largest {abs(estimate[peak] - truth[peak]):.3g} deg/s at "
                 f"{t[peak]:g} s, off the scale)")
    ax.legend(loc="lower right")
    fig.tight_layout()
    save(fig, out, "offset")
    plt.close(fig)


def allan_terms(model_file):
    """Fitted terms from the comments the allan sink writes into its model file."""
    terms = {}
    if model_file.exists():
        text = model_file.read_text()
        for name in ("quantization", "angle_random_walk", "bias_instability", "rate_random_walk",
                     "rate_ramp"):
            m = re.search(rf"^# {name} = (\S+)", text, re.M)
            if m:
                terms[name] = float(m[1])
        m = re.search(r"^# gauss_markov_sigma = (\S+) .*gauss_markov_tau_s = (\S+) ", text,
                      re.M)
        if m:
            terms["gauss_markov"] = (float(m[1]), float(m[2]))
    return terms


def term_curve(name, value, tau):
    """Allan deviation of one noise term (IEEE 952; Gauss-Markov: exact for a first-order
    process of stationary std sigma and correlation time T)."""
    import numpy as np
    if name == "quantization":
        return math.sqrt(3.0) * value / tau
    if name == "angle_random_walk":
        return value / np.sqrt(tau)
    if name == "bias_instability":
        return math.sqrt(2 * math.log(2) / math.pi) * value + 0 * tau
    if name == "rate_random_walk":
        return value * np.sqrt(tau / 3.0)
    if name == "rate_ramp":
        return value * tau / math.sqrt(2.0)
    sigma, corr = value
    r = tau / corr
    var = (2 * sigma**2 / r**2) * (r - 1.5 + 2 * np.exp(-r) - 0.5 * np.exp(-2 * r))
    return np.sqrt(var)


def allan_figure(out, plt):
    import numpy as np
    d = read_csv(out / "gyro_allan.csv")
    tau = d["tau_s"]
    print(f"gyro_allan.csv: {tau.size} cluster times, {tau.min():g} .. {tau.max():g} s")
    report_range("deviation", d["deviation"])
    report_range("model_deviation", d["model_deviation"])
    terms = allan_terms(out / "gyro_allan_model.toml")
    fig, ax = plt.subplots(figsize=(8, 6))
    ax.fill_between(tau, d["low"], d["high"], color="0.8", lw=0, label="confidence interval")
    ax.loglog(tau, d["deviation"], "ko", ms=3, label="Allan deviation")
    ax.loglog(tau, d["model_deviation"], "k-", lw=1.2, label="fit (sum of the terms)")
    total = np.zeros_like(tau)
    labels = {"quantization": ("quantization Q", "deg"),
              "angle_random_walk": ("angle random walk N", "deg/s/sqrt(Hz)"),
              "bias_instability": ("bias instability B", "deg/s"),
              "rate_random_walk": ("rate random walk K", "deg/s/sqrt(s)"),
              "rate_ramp": ("rate ramp R", "deg/s^2"), "gauss_markov": ("Gauss-Markov", "")}
    for name, value in terms.items():
        curve = term_curve(name, value, tau)
        total += curve**2
        label, unit = labels[name]
        text = (f"{label}: sigma {value[0]:.3g} deg/s, tau {value[1]:.3g} s"
                if name == "gauss_markov" else f"{label} = {value:.3g} {unit}")
        ax.loglog(tau, curve, "--", lw=0.9, label=text)
    if terms:
        mismatch = np.max(np.abs(np.sqrt(total) / d["model_deviation"] - 1))
        print(f"  terms from gyro_allan_model.toml: {', '.join(terms)}; their sum matches "
              f"model_deviation within {100 * mismatch:.2g} %")
    ax.set_ylim(0.1 * np.nanmin(d["deviation"]), 3 * np.nanmax(d["deviation"]))
    ax.set(xlabel="cluster time tau (s)", ylabel="Allan deviation (deg/s)",
           title="Allan deviation of the temperature-corrected rate at rest")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    save(fig, out, "allan")
    plt.close(fig)


def number(text):
    return float(text) if text not in ("", None) else float("nan")


def tradeoff_figure(path, plt):
    import numpy as np
    rows = list(csv.DictReader(path.open()))
    if not rows:
        fail(f"{path} has no rows")
    print(f"{path.name}: {len(rows)} runs")
    print(f"  {'chain':>7} {'cut-off Hz':>10} {'R':>8} {'q':>8} {'atten. dB':>9} {'rise s':>8} "
          f"{'settle s':>8} {'resid. bias':>11}")
    for r in rows:
        print(f"  {r['chain']:>7} {float(r['cutoff_hz']):10.3g} {r['measurement_variance']:>8} "
              f"{r['signal_variance_per_step']:>8} {number(r['attenuation_db']):9.2f} "
              f"{number(r['rise_time_s']):8.3f} {number(r['settling_time_s']):8.3f} "
              f"{number(r['residual_bias']):11.5f}")
    fig, ax = plt.subplots(figsize=(8, 6))
    for chain, style in (("lowpass", "s-"), ("ekf", "o")):
        sel = [r for r in rows if r["chain"] == chain]
        if not sel:
            continue
        rise = np.array([number(r["rise_time_s"]) for r in sel])
        att = np.array([number(r["attenuation_db"]) for r in sel])
        report_range(f"{chain} rise time (s)", rise)
        report_range(f"{chain} attenuation (dB)", att)
        order = np.argsort(rise)
        if chain == "lowpass":
            ax.plot(rise[order], att[order], style, color="tab:green",
                    label="low-pass alone, cut-off swept")
            for r, a, row in zip(rise, att, sel):
                ax.annotate(f"{float(row['cutoff_hz']):g} Hz", (r, a), fontsize=7,
                            xytext=(4, -10), textcoords="offset points")
        else:
            rvals = sorted({float(r["measurement_variance"]) for r in sel})
            q = np.array([float(r["signal_variance_per_step"]) for r in sel])
            sizes = 12 + 10 * (np.log10(q) - np.log10(q).min())
            cmap = plt.get_cmap("viridis")
            for i, rv in enumerate(rvals):
                sub = [j for j, r in enumerate(sel) if float(r["measurement_variance"]) == rv]
                ax.scatter(rise[sub], att[sub], s=sizes[sub], zorder=3,
                           color=cmap(i / max(1, len(rvals) - 1)),
                           label=f"EKF, measurement_variance {rv:g}")
            ax.text(0.02, 0.95, "EKF marker size: signal_variance_per_step "
                    f"({q.min():g} smallest, {q.max():g} largest)", transform=ax.transAxes,
                    fontsize=8)
    ax.set_xscale("log")
    reference = [number(r["attenuation_db"]) for r in rows if r["chain"] == "lowpass"]
    floor = min(reference) - 3 if reference else -math.inf
    hidden = [r for r in rows if number(r["attenuation_db"]) < floor]
    if hidden:
        ax.set_ylim(bottom=floor)
        ax.text(0.02, 0.02, "off the scale: " + "; ".join(
            f"R {r['measurement_variance']}, q {r['signal_variance_per_step']}: "
            f"{number(r['attenuation_db']):.1f} dB, rise {number(r['rise_time_s']):.2g} s"
            for r in hidden), transform=ax.transAxes, fontsize=7)
    ax.set(xlabel="10-90 % rise time at the step (s)",
           ylabel="static noise attenuation against the raw signal (dB)",
           title="Attenuation against adaptation")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    save(fig, path.parent, "tradeoff")
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="the folder the graphs wrote into")
    parser.add_argument("--calibration", type=Path,
                        help="the calibration correct.toml used (default: OUT/gyro_calibration.toml)")
    parser.add_argument("--tradeoff", type=Path, help="tradeoff.csv from scripts/gyro/tradeoff.sh")
    parser.add_argument("--tradeoff-only", action="store_true",
                        help="with --tradeoff: that figure only")
    parser.add_argument("--table-only", action="store_true", help="print the metrics table only")
    args = parser.parse_args()
    out = args.out
    if args.tradeoff_only and not args.tradeoff:
        fail("--tradeoff-only needs --tradeoff FILE")
    if not args.tradeoff_only:
        metrics_table(out)
    if args.table_only:
        return
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        fail("matplotlib is missing (Debian: apt-get install python3-matplotlib)")
    if args.tradeoff:
        tradeoff_figure(args.tradeoff, plt)
        if args.tradeoff_only:
            return
    d = read_csv(out / "gyro_corrected.csv")
    correction_figure(out, d, plt)
    calibration = args.calibration or out / "gyro_calibration.toml"
    if calibration.exists():
        offset_figure(out, d, calibration, plt)
    else:
        print(f"no {calibration}: offset figure skipped (give --calibration)")
    if (out / "gyro_smoothed.csv").exists():
        beyond_figure(out, d, read_csv(out / "gyro_smoothed.csv"), plt)
    else:
        print(f"no {out / 'gyro_smoothed.csv'}: figure of the smoother and the adaptive EKF "
              "skipped (run graphs/gyro/smooth.toml)")
    if (out / "gyro_allan.csv").exists():
        allan_figure(out, plt)
    else:
        print(f"no {out / 'gyro_allan.csv'}: Allan figure skipped (run graphs/gyro/identify.toml)")


if __name__ == "__main__":
    main()
