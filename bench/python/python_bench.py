#!/usr/bin/env python3
"""The Python module's costs, as ratios against references timed in the same run.

    PYTHONPATH=build/python /usr/bin/python3 bench/python/python_bench.py [--cli build/bin/sensorflow]

1. Per-call overhead of Graph.run: a 5-block graph (array -> gain -> offset -> gain -> offset ->
   gain -> array) on 1000 samples, against numpy doing the same five operations on the same array.
   Goal: below 1 ms per call.
2. A 4th-order Butterworth on 10 M samples: Graph.run on the array against the `sensorflow`
   command running the same graph on the same samples in a float64 file (binary_source, the
   fastest file source; the file is in the page cache). Goal: Python >= 0.9x the command.
   scipy.signal.sosfilt on the same array for scale.
3. A block written in Python (a gain in numpy) against the native gain, on 10 M samples: what
   prototyping in Python costs per sample and per chunk.

Times are wall-clock, best of N (the machine's other load only ever adds time).
"""
import argparse
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy.signal

import sensorflow as sf

CHAIN = """
[graph]
connections = ["src -> a -> b -> c -> d -> e -> out"]
[blocks.src]
type = "csv_source"
path = "unused.csv"
sample_rate_hz = 1000.0
[blocks.a]
type = "gain"
k = 1.5
[blocks.b]
type = "offset"
c = 0.25
[blocks.c]
type = "gain"
k = 0.5
[blocks.d]
type = "offset"
c = -1.0
[blocks.e]
type = "gain"
k = 2.0
[blocks.out]
type = "null"
"""

FILTER = """
[graph]
connections = ["src.x -> lp -> out"]
[blocks.src]
type = "binary_source"
path = "{path}"
channels = ["x"]
sample_rate_hz = 1000.0
[blocks.lp]
type = "{filter}"
{params}
[blocks.out]
type = "null"
"""


def best(fn, reps):
    times = []
    for _ in range(reps):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


@sf.register_block
class PythonGain:
    spec = {"type": "py_gain", "doc": "Multiplies by k (in numpy).", "inputs": ["in"],
            "outputs": ["out"], "params": {"k": {"type": "real", "default": 1.0}}}

    def start(self, ctx):
        self.k = ctx.params["k"]

    def process(self, inputs, outputs):
        np.multiply(inputs[0], self.k, out=outputs[0])


def overhead(reps):
    g = sf.Graph.from_toml(CHAIN)
    x = np.random.default_rng(1).normal(size=1000)
    r = g.run(inputs={"src": x}, outputs=["e"])
    assert np.allclose(r["e"], (((x * 1.5 + 0.25) * 0.5) - 1.0) * 2.0)
    t_run = best(lambda: g.run(inputs={"src": x}, outputs=["e"]), reps)
    t_numpy = best(lambda: (((x * 1.5 + 0.25) * 0.5) - 1.0) * 2.0, reps)
    print(f"run() of a 5-block graph on 1000 samples: {t_run * 1e3:.3f} ms per call "
          f"(goal < 1 ms: {'met' if t_run < 1e-3 else 'missed'}); numpy, the same 5 operations: "
          f"{t_numpy * 1e6:.1f} us")


def filter_throughput(cli, reps, n):
    x = np.random.default_rng(2).normal(size=n)
    params = 'order = 4\ncutoff_hz = 50.0'
    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / "x.f64"
        x.astype("<f8").tofile(path)
        graph = pathlib.Path(folder) / "filter.toml"
        graph.write_text(FILTER.format(path=path, filter="butterworth", params=params))
        g = sf.Graph.load(graph)
        check = g.run(inputs={"src": {"x": x}}, outputs=["lp"])["lp"]
        sos = scipy.signal.butter(4, 50.0, fs=1000.0, output="sos")
        assert np.allclose(check, scipy.signal.sosfilt(sos, x), rtol=0, atol=1e-9)
        t_python = best(lambda: g.run(inputs={"src": {"x": x}}), reps)
        t_cli = best(lambda: subprocess.run([cli, "run", str(graph), "--quiet"], check=True,
                                            capture_output=True), reps)
        t_scipy = best(lambda: scipy.signal.sosfilt(sos, x), max(1, reps // 2))
        # the command's fixed cost (start, plugins, plan) on a file of one sample
        x[:1].astype("<f8").tofile(path)
        t_fixed = best(lambda: subprocess.run([cli, "run", str(graph), "--quiet"], check=True,
                                              capture_output=True), reps)
    ratio = t_cli / t_python
    block_ratio = (t_cli - t_fixed) / t_python
    print(f"butterworth (4th order) on {n / 1e6:g} M samples: Graph.run {n / t_python / 1e6:.0f} "
          f"M samples/s, the command on the same samples from a file {n / t_cli / 1e6:.0f} M/s: "
          f"ratio {ratio:.2f}, {block_ratio:.2f} without the command's {t_fixed * 1e3:.0f} ms "
          f"of start-up (goal >= 0.9: {'met' if min(ratio, block_ratio) >= 0.9 else 'missed'}); "
          f"scipy.signal.sosfilt {n / t_scipy / 1e6:.0f} M/s")


def python_block_cost(reps, n):
    x = np.random.default_rng(3).normal(size=n)
    base = """
[graph]
connections = ["src -> a -> out"]
[blocks.src]
type = "csv_source"
path = "unused.csv"
sample_rate_hz = 1000.0
[blocks.a]
type = "gain"
k = 1.5
[blocks.out]
type = "null"
"""
    native = sf.Graph.from_toml(base)
    python = sf.Graph.from_toml(base.replace('type = "gain"\nk = 1.5', 'type = "py_gain"\nk = 1.5'))
    assert np.array_equal(native.run(inputs={"src": x[:10000]}, outputs=["a"])["a"],
                          python.run(inputs={"src": x[:10000]}, outputs=["a"])["a"])
    t_native = best(lambda: native.run(inputs={"src": x}), reps)
    t_python = best(lambda: python.run(inputs={"src": x}), reps)
    chunks = n / 4096
    print(f"a gain written in Python vs the native gain on {n / 1e6:g} M samples: "
          f"{t_native / t_python:.2f}x the speed ({(t_python - t_native) / n * 1e9:.2f} ns more "
          f"per sample, {(t_python - t_native) / chunks * 1e6:.1f} us per 4096-sample chunk)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    root = pathlib.Path(__file__).resolve().parents[2]
    parser.add_argument("--cli", default=os.environ.get("SENSORFLOW",
                                                        str(root / "build/bin/sensorflow")))
    parser.add_argument("--reps", type=int, default=7)
    parser.add_argument("--samples", type=float, default=10e6)
    args = parser.parse_args()
    n = int(args.samples)
    overhead(args.reps * 30)
    filter_throughput(args.cli, args.reps, n)
    python_block_cost(args.reps, n)
    return 0


if __name__ == "__main__":
    sys.exit(main())
