# Arrays go in without a copy, and a long recording runs in bounded memory.
import resource

import numpy as np
import sensorflow as sf

GRAPH = """
[graph]
connections = ["src -> lp -> out"]
[blocks.src]
type = "csv_source"
path = "x.csv"
sample_rate_hz = 1000.0
[blocks.lp]
type = "butterworth"
order = 4
cutoff_hz = 50.0
[blocks.out]
type = "stats"
"""


def peak_rss_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def test_ten_million_samples_are_read_in_place():
    g = sf.Graph.from_toml(GRAPH)
    g.run(inputs={"src": np.zeros(1000)})  # plugins and buffers in place first
    x = np.random.default_rng(4).normal(size=10_000_000)  # 76 MiB
    before = peak_rss_mib()
    r = g.run(inputs={"src": x})
    grown = peak_rss_mib() - before
    assert r.figures["out.count"] == 10_000_000
    # a copy of the input would add 76 MiB; the runtime's buffers are a few chunks
    assert grown < 20, f"peak memory grew by {grown:.1f} MiB"
    # the same samples as float32, or strided, are converted a chunk at a time, not copied whole
    y = x.astype(np.float32)
    before = peak_rss_mib()
    g.run(inputs={"src": y})
    g.run(inputs={"src": x[::2]})
    assert peak_rss_mib() - before < 20
