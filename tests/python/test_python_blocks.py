# Blocks written in Python: declared by a spec dict, run by the runtime like native ones.
import numpy as np
import pytest
import sensorflow as sf


@sf.register_block
class Clip:
    spec = {
        "type": "py_clip",
        "doc": "Limits the input to +-limit.",
        "inputs": ["in"],
        "outputs": [{"name": "out", "doc": "the clipped input"}],
        "params": {"limit": {"type": "real", "default": 1.0, "min": 0.0, "unit": "deg/s",
                             "doc": "largest magnitude kept"}},
        "missing": ("propagate", "a missing input sample gives a missing output"),
    }

    def start(self, ctx):
        self.limit = ctx.params["limit"]
        ctx.outputs[0].unit = ctx.inputs[0].unit

    def process(self, inputs, outputs):
        np.clip(inputs[0], -self.limit, self.limit, out=outputs[0])


@sf.register_block
class Peak:
    spec = {"type": "py_peak", "doc": "Reports the largest magnitude.", "inputs": ["in"]}

    def start(self, ctx):
        self.peak = 0.0

    def process(self, inputs, outputs):
        if len(inputs[0]):
            self.peak = max(self.peak, float(np.nanmax(np.abs(inputs[0]))))

    def finish(self):
        return {"peak": (self.peak, "deg/s")}


GRAPH = """
[graph]
connections = ["src -> clip -> peak", "clip -> file"]
[blocks.src]
type = "csv_source"
path = "in.csv"
unit = "deg/s"
[blocks.clip]
type = "py_clip"
limit = 0.5
[blocks.peak]
type = "py_peak"
[blocks.file]
type = "stats"
"""


def test_a_python_block_runs_in_a_graph_and_reports():
    x = np.sin(np.linspace(0, 20, 10000))
    r = sf.Graph.from_toml(GRAPH).run(inputs={"src": x}, sample_rate_hz=100.0,
                                      outputs=["clip.out"], units="deg/s")
    assert np.array_equal(r["clip.out"], np.clip(x, -0.5, 0.5))
    assert r.figures["peak.peak"] == 0.5 and r.figure_units["peak.peak"] == "deg/s"
    assert r.streams["clip.out"]["unit"] == "deg/s"
    assert r.figures["file.count"] == 10000


def test_it_is_described_and_checked_like_a_native_block():
    d = sf.describe("py_clip")
    assert d["plugin"].startswith("python:") and d["plugin"].endswith("Clip")
    limit = [p for p in d["parameters"] if p["name"] == "limit"][0]
    assert limit["default"] == 1.0 and limit["unit"] == "deg/s"
    with pytest.raises(sf.GraphError, match="limit"):
        sf.Graph.from_toml(GRAPH.replace("limit = 0.5", "limit = -1.0")).validate(
            inputs={"src": np.zeros(3)}, sample_rate_hz=1.0)


def test_it_is_applied_per_channel_and_with_any_chunk_size():
    x = np.random.default_rng(2).normal(size=(3000, 3))
    for chunk in (1, 7, 4096):
        g = sf.Graph.from_toml(GRAPH, chunk_size=chunk)
        r = g.run(inputs={"src": x}, sample_rate_hz=100.0, outputs=["clip.out"])
        assert np.array_equal(r["clip.out"], np.clip(x, -0.5, 0.5))


def test_a_python_exception_is_a_run_error_naming_the_block():
    @sf.register_block
    class Broken:
        spec = {"type": "py_broken", "doc": "Fails.", "inputs": ["in"], "outputs": ["out"]}

        def process(self, inputs, outputs):
            raise ZeroDivisionError("no luck")

    g = sf.Graph.from_toml(GRAPH.replace('type = "py_clip"\nlimit = 0.5', 'type = "py_broken"'))
    with pytest.raises(sf.RunError, match=r"clip.*py_broken.*ZeroDivisionError: no luck"):
        g.run(inputs={"src": np.zeros(10)}, sample_rate_hz=1.0)


def test_a_class_defined_again_takes_its_type_over():
    for k in (2.0, 3.0):
        class Twice:
            factor = k
            spec = {"type": "py_times", "doc": "Multiplies.", "inputs": ["in"],
                    "outputs": ["out"]}

            def process(self, inputs, outputs):
                outputs[0][:] = self.factor * inputs[0]

        sf.register_block(Twice)
        g = sf.Graph.from_toml(GRAPH.replace('type = "py_clip"\nlimit = 0.5', 'type = "py_times"'))
        assert np.array_equal(g.run(inputs={"src": np.ones(4)}, sample_rate_hz=1.0,
                                    outputs=["clip"])["clip"], np.full(4, k))
    with pytest.raises(ValueError, match="exists already"):
        sf.register_block(type("Fake", (), {"spec": {"type": "butterworth", "doc": "x",
                                                     "inputs": ["in"]},
                                            "process": lambda self, i, o: None}))


def test_spec_mistakes_are_named():
    with pytest.raises(ValueError, match="parameter type 'complex'"):
        sf.register_block(type("Bad", (), {"spec": {"type": "py_bad", "doc": "x",
                                                    "params": {"a": {"type": "complex"}}},
                                           "process": lambda self, i, o: None}))
