# Pushing data piece by piece (Graph.open, Graph.iterate), and Ctrl-C.
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
import sensorflow as sf

FIG4 = "graphs/paper/fig4_step.toml"


def test_pushed_pieces_give_what_one_run_gives(source_dir):
    g = sf.Graph.load(source_dir / FIG4)
    whole = g.run(outputs=["truth", "offset", "ekf.signal"])
    truth, offset = whole["truth"], whole["offset"]
    pieces = []
    with g.open(inputs={"truth": 1, "offset": 1}, outputs=["ekf.signal"]) as stream:
        for start in range(0, len(truth), 333):
            stream.push(truth=truth[start:start + 333], offset=offset[start:start + 333])
            got = stream.pull()["ekf.signal"]
            assert len(got) == min(333, len(truth) - start)  # everything pushed is through
            pieces.append(got)
        rest = stream.close()
    assert np.array_equal(np.concatenate(pieces + [rest["ekf.signal"]]), whole["ekf.signal"])
    assert rest.figures["error_stats.rms"] == whole.figures["error_stats.rms"]


def test_iterate_runs_over_chunks_in_bounded_memory():
    g = sf.Graph.from_toml("""
[graph]
connections = ["src.gyro -> lp -> out"]
[blocks.src]
type = "csv_source"
path = "x.csv"
sample_rate_hz = 100.0
[blocks.lp]
type = "butterworth"
cutoff_hz = 2.0
[blocks.out]
type = "stats"
""")
    x = np.random.default_rng(3).normal(size=(10000, 3))
    whole = g.run(inputs={"src": {"gyro": x}}, outputs=["lp"])["lp"]
    chunks = ({"gyro": x[i:i + 1000]} for i in range(0, len(x), 1000))
    results = list(g.iterate(chunks, inputs={"src": {"gyro": 3}}, outputs=["lp"]))
    assert np.array_equal(np.concatenate([r["lp"] for r in results]), whole)
    assert [results[-1].figures[f"out[{c}].count"] for c in "xyz"] == [10000] * 3


def test_a_timed_stream_carries_its_timestamps():
    g = sf.Graph.from_toml("""
[graph]
connections = ["src -> k -> out"]
[blocks.src]
type = "csv_source"
path = "x.csv"
[blocks.k]
type = "gain"
k = -1.0
[blocks.out]
type = "stats"
""")
    with g.open(inputs={"src": 1}, outputs=["k"], sample_rate_hz=10.0, timed=True) as s:
        s.push(np.arange(5.0), time=np.array([0.0, 0.1, 0.25, 0.3, 0.4]))
        r = s.pull()
        assert np.array_equal(r["k"], -np.arange(5.0))
        assert np.array_equal(r.times["k"], [0.0, 0.1, 0.25, 0.3, 0.4])
        with pytest.raises(ValueError, match="give time="):
            s.push(np.arange(2.0))


def test_a_failure_in_a_stream_is_raised_by_pull():
    @sf.register_block
    class FailsAtThree:
        spec = {"type": "py_fails_at_three", "doc": "Fails on 3.", "inputs": ["in"],
                "outputs": ["out"]}

        def process(self, inputs, outputs):
            if (inputs[0] == 3).any():
                raise RuntimeError("met a three")
            outputs[0][:] = inputs[0]

    g = sf.Graph.from_toml("""
[graph]
connections = ["src -> f -> out"]
[blocks.src]
type = "csv_source"
path = "x.csv"
sample_rate_hz = 1.0
[blocks.f]
type = "py_fails_at_three"
[blocks.out]
type = "stats"
""")
    s = g.open(inputs={"src": 1}, outputs=["f"])
    s.push(np.array([1.0, 2.0]))
    assert np.array_equal(s.pull()["f"], [1.0, 2.0])
    s.push(np.array([3.0]))
    with pytest.raises(sf.RunError, match="met a three"):
        s.pull()


INTERRUPTED = textwrap.dedent("""
    import sys, time, sensorflow as sf
    g = sf.Graph.from_toml('''
    [graph]
    connections = ["noise -> lp -> out"]
    [blocks.noise]
    type = "white_noise"
    std_dev = 1.0
    sample_rate_hz = 1000.0
    duration_s = 1e9
    [blocks.lp]
    type = "butterworth"
    cutoff_hz = 10.0
    [blocks.out]
    type = "stats"
    ''')
    print("running", flush=True)
    try:
        g.run()
    except KeyboardInterrupt:
        print("interrupted", time.monotonic(), flush=True)
        sys.exit(3)
""")


def test_ctrl_c_stops_a_run_within_a_second():
    p = subprocess.Popen([sys.executable, "-c", INTERRUPTED], stdout=subprocess.PIPE, text=True,
                         env=dict(os.environ))
    assert p.stdout.readline().strip() == "running"
    time.sleep(0.5)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=10)
    assert p.returncode == 3, out
    stopped = float(out.split()[-1])
    assert stopped - sent < 1.0
