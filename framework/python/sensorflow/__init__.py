"""sensorflow in Python: run graphs on numpy arrays, in process.

The same runtime as the ``sensorflow`` command: graphs are TOML files, checked in full before
anything runs; blocks come from the same plugins. Arrays go in in place of source blocks and come
back from any stream of the graph::

    import numpy as np, sensorflow as sf
    g = sf.Graph.load("graphs/demo/noisy_sine.toml", set={"scaled.k": 2})
    r = g.run(inputs={"src": np.random.randn(1000)}, sample_rate_hz=100.0,
              outputs=["scaled.out"])
    r["scaled.out"]        # numpy array; r.figures holds what the sinks reported

A bad graph raises GraphError, whose ``diagnostics`` carry file, line, column, message and hint;
a run that fails raises RunError with the message the command prints. Ctrl-C stops a run.
"""
from __future__ import annotations

import json
import math
import os
from typing import Any, Dict, Iterable, Iterator, List, Mapping, NamedTuple, Optional, Sequence, Union

import numpy as np

from . import _paths
from . import _sensorflow as _native

__all__ = [
    "Diagnostic", "GraphError", "RunError", "Graph", "Result", "Stream",
    "blocks", "describe", "plugins", "register_block",
]


class Diagnostic(NamedTuple):
    """One problem found in a graph: where it is and how to fix it."""
    file: str      #: the graph file, or "inputs" / "outputs[K]" for what run() was asked
    line: int      #: from 1; 0 when the place has no line
    column: int
    message: str
    hint: str      #: how to fix it; may be empty


class GraphError(Exception):
    """The graph cannot run: every problem found, each located (``diagnostics``)."""

    def __init__(self, message: str, diagnostics: Sequence[tuple] = ()):
        super().__init__(message)
        self.diagnostics: List[Diagnostic] = [Diagnostic(*d) for d in diagnostics]


class RunError(Exception):
    """A run failed; the message names the block, and the sample or file row."""


_native._init([os.path.join(os.path.dirname(os.path.abspath(__file__)), _paths.PLUGIN_DIR)],
              GraphError, RunError)


def blocks() -> Dict[str, str]:
    """Every block type: {type: what it does, in one line}."""
    return _native.blocks()


def describe(block_type: str) -> Dict[str, Any]:
    """A block type's ports, parameters (types, units, limits, defaults), missing-data policy.

    Raises KeyError, with the nearest known name, for an unknown type."""
    return _native.describe(block_type)


def plugins() -> Dict[str, List[Dict[str, Any]]]:
    """Plugin files: "loaded" (with their blocks), "failed" (with why), "conflicts"."""
    return _native.plugins()


def register_block(cls: type, replace: bool = True) -> type:
    """Makes a Python class a block type that graphs can use (also as a class decorator).

    The class has a ``spec`` dict (type, doc, inputs, outputs, params, missing) and methods
    ``start(ctx)`` (optional: ctx.params, ctx.inputs, ctx.outputs whose unit and name it may
    set), ``process(inputs, outputs)`` (lists of numpy views of one chunk: fill the outputs,
    which are as long as the inputs) and ``finish()`` (optional: returns {figure: value or
    (value, unit)}). Ports are one channel; on a multichannel stream the block is applied per
    channel, like a C++ one. ``replace`` lets a class defined again (a notebook cell run twice)
    take the type over."""
    _native.register_block(cls, dict(cls.spec), replace)
    return cls


def _toml_literal(value: Any) -> str:
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, np.ndarray):
        return _toml_literal(value.tolist())
    if isinstance(value, Mapping):
        return "{ " + ", ".join(f"{json.dumps(str(k))} = {_toml_literal(v)}"
                                for k, v in value.items()) + " }"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_literal(v) for v in value) + "]"
    raise TypeError(f"cannot write a {type(value).__name__} as a graph parameter")


def _overrides(settings: Optional[Mapping[str, Any]]) -> List[str]:
    return [f"{key}={_toml_literal(value)}" for key, value in (settings or {}).items()]


def _default_channels(count: int) -> List[str]:
    return list("xyz"[:count]) if count <= 3 else [f"c{i}" for i in range(count)]


def _per_block(value: Any, block: str, blocks: Sequence[str], what: str) -> Any:
    """A per-input argument: one value for every input, or a dict by block name."""
    if isinstance(value, Mapping) and not isinstance(value, np.ndarray):
        unknown = set(value) - set(blocks)
        if unknown:
            raise ValueError(f"{what}: no input named {sorted(unknown)} (inputs: {list(blocks)})")
        return value.get(block)
    return value


def _checked_rate(rate: Any, block: str) -> Optional[float]:
    if rate is None:
        return None
    rate = float(rate)
    if not math.isfinite(rate) or rate <= 0:
        raise ValueError(f"sample_rate_hz for '{block}': {rate} Hz; a rate is positive")
    return rate


def _checked_time(t: Any, block: str, n: int) -> np.ndarray:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or len(t) != n:
        raise ValueError(f"time for '{block}': {n} timestamps expected, one per sample, "
                         f"got shape {t.shape}")
    bad = np.flatnonzero(~np.isfinite(t))
    if len(bad):
        raise ValueError(f"time for '{block}': sample {bad[0]} has no finite time ({t[bad[0]]})")
    back = np.flatnonzero(np.diff(t) <= 0)
    if len(back):
        i = back[0] + 1
        raise ValueError(f"time for '{block}': sample {i} ({t[i]} s) does not come after "
                         f"sample {i - 1} ({t[i - 1]} s): times must increase")
    return t


def _port_arrays(block: str, data: Any) -> Dict[str, np.ndarray]:
    ports = data if isinstance(data, Mapping) else {"": data}
    arrays = {}
    for port, values in ports.items():
        a = np.asarray(values)  # an array stays itself: it is read in place
        if a.dtype.kind not in "fiu":
            raise TypeError(f"inputs['{block}']{'.' + port if port else ''}: an array of "
                            f"{a.dtype} cannot be a stream; use floats or integers")
        if a.ndim == 2 and a.shape[1] == 0:
            raise ValueError(f"inputs['{block}']{'.' + port if port else ''}: an array of "
                             f"shape {a.shape} has no channels")
        if a.ndim not in (1, 2):
            raise ValueError(f"inputs['{block}']{'.' + port if port else ''}: a stream is "
                             f"(samples,) or (samples, channels), not {a.shape}")
        arrays[port] = a
    lengths = {p: len(a) for p, a in arrays.items()}
    if len(set(lengths.values())) > 1:
        raise ValueError(f"inputs['{block}']: the ports differ in length: {lengths}")
    return arrays


def _port_request(block: str, port: str, channel_count: Optional[int], units: Any,
                  channels: Any, blocks: Sequence[str]) -> dict:
    key = f"{block}.{port}" if port else block
    unit = ""
    if isinstance(units, Mapping):
        unit = units.get(key, units.get(block, "") if not isinstance(units.get(block), Mapping)
                         else units[block].get(port, ""))
    elif isinstance(units, str):
        unit = units
    names: List[str] = []
    if channel_count is not None:
        given = channels.get(key, channels.get(block)) if isinstance(channels, Mapping) else channels
        names = list(given) if given is not None else _default_channels(channel_count)
        if len(names) != channel_count:
            raise ValueError(f"channels for '{key}': {channel_count} names expected, got {names}")
    return {"name": port, "unit": unit or "", "channels": names}


def _scalar_ports_first(ports: List[dict]) -> List[dict]:
    # the order array_input declares its ports in: one-channel ones, then multichannel ones
    return [p for p in ports if not p["channels"]] + [p for p in ports if p["channels"]]


def _input_requests(inputs: Mapping[str, Any], sample_rate_hz: Any, time: Any, units: Any,
                    channels: Any) -> tuple:
    blocks_fed = list(inputs)
    requests, kept = [], []
    for block, data in inputs.items():
        arrays = _port_arrays(block, data)
        n = len(next(iter(arrays.values())))
        ports = []
        for port, a in arrays.items():
            p = _port_request(block, port, a.shape[1] if a.ndim == 2 else None, units,
                              channels, blocks_fed)
            p["array"] = a
            ports.append(p)
            kept.append(a)
        rate = _checked_rate(_per_block(sample_rate_hz, block, blocks_fed, "sample_rate_hz"), block)
        t = _per_block(time, block, blocks_fed, "time")
        start = 0.0
        if t is not None:
            t = _checked_time(t, block, n)
            kept.append(t)
            start = float(t[0]) if n else 0.0
            if rate is None and n > 1:
                rate = 1.0 / float(np.median(np.diff(t)))
        requests.append({"block": block, "ports": _scalar_ports_first(ports), "time": t,
                         "sample_rate_hz": rate, "start_time_s": start})
    return requests, kept


class Result:
    """What a run gave back.

    ``outputs``: {"block.port": array}, (samples,) or (samples, channels); ``times``: the
    timestamps of outputs on irregular streams; ``streams``: each output's unit, channel names,
    rate; ``figures``: {"block.figure": value} that the sinks reported (``figure_units`` their
    units); ``lines``: what blocks printed; ``missing``: the missing-data reports; ``notes``:
    what the runtime did that a user should know."""

    def __init__(self, native: dict):
        self.outputs: Dict[str, np.ndarray] = {}
        self.times: Dict[str, np.ndarray] = {}
        self.streams: Dict[str, Dict[str, Any]] = {}
        for o in native.get("outputs", []):
            self.outputs[o["name"]] = o["data"]
            if o["time"] is not None:
                self.times[o["name"]] = o["time"]
            self.streams[o["name"]] = {k: o[k] for k in
                                       ("unit", "channels", "sample_rate_hz", "start_time_s")}
        self.figures: Dict[str, float] = {}
        self.figure_units: Dict[str, str] = {}
        self.lines: List[str] = []
        for r in native.get("reports", []):
            for name, value, unit in r["figures"]:
                self.figures[f"{r['block']}.{name}"] = value
                self.figure_units[f"{r['block']}.{name}"] = unit
            self.lines += [f"{r['block']}: {line}" for line in r["lines"]]
        self.missing: List[Dict[str, Any]] = native.get("missing", [])
        self.notes: List[str] = native.get("notes", [])
        self.source_samples: int = native.get("source_samples", 0)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.outputs[name]

    def __repr__(self) -> str:
        shapes = {k: v.shape for k, v in self.outputs.items()}
        return f"Result(outputs={shapes}, figures={len(self.figures)})"


class Graph:
    """A graph file (or text) with its parameter overrides, ready to validate and run."""

    def __init__(self, source: "_native.GraphSource"):
        self._source = source

    @classmethod
    def load(cls, path: Union[str, os.PathLike], set: Optional[Mapping[str, Any]] = None,
             include: Sequence[Union[str, os.PathLike]] = (), chunk_size: Optional[int] = None,
             out_dir: Union[str, os.PathLike] = ".", strict_missing: bool = False,
             allow_outside_out: bool = False) -> "Graph":
        """A graph file. ``set``: {"block.param": value} as ``--set``; ``include``: parameter
        fragments as ``--include``; ``out_dir``: where the graph's file sinks write (``--out``).
        Nothing is read until validate() or run()."""
        s = _native.GraphSource()
        s.file = os.fspath(path)
        s.overrides = _overrides(set)
        s.includes = [os.fspath(p) for p in include]
        s.chunk_size = chunk_size
        s.out_dir = os.fspath(out_dir)
        s.strict_missing = strict_missing
        s.outputs_anywhere = allow_outside_out
        return cls(s)

    @classmethod
    def from_toml(cls, text: str, name: str = "<graph>", base_dir: Union[str, os.PathLike] = ".",
                  **options: Any) -> "Graph":
        """A graph given as TOML text; ``name`` is what messages call it, and relative input
        paths in it are relative to ``base_dir``. Options as for load()."""
        base = os.fspath(base_dir)
        g = cls.load(name if base == "." else os.path.join(base, name), **options)
        g._source.text = text
        return g

    def with_settings(self, set: Mapping[str, Any]) -> "Graph":
        """The same graph with more parameter overrides."""
        s = _native.GraphSource()
        for field in ("file", "text", "includes", "chunk_size", "out_dir", "strict_missing",
                      "outputs_anywhere"):
            setattr(s, field, getattr(self._source, field))
        s.overrides = list(self._source.overrides) + _overrides(set)
        return Graph(s)

    def validate(self, inputs: Optional[Mapping[str, Any]] = None,
                 outputs: Sequence[str] = (), sample_rate_hz: Any = None, time: Any = None,
                 units: Any = None, channels: Any = None) -> str:
        """Checks everything a run would, runs nothing, and returns the resolved plan (the text
        of ``sensorflow validate``). Raises GraphError."""
        requests, _kept = _input_requests(inputs or {}, sample_rate_hz, time, units, channels)
        return _native.validate(self._source, requests, list(outputs))

    def run(self, inputs: Optional[Mapping[str, Any]] = None, outputs: Sequence[str] = (),
            sample_rate_hz: Any = None, time: Any = None, units: Any = None,
            channels: Any = None) -> Result:
        """Runs the graph to its end.

        ``inputs``: {source block: array} feeds an array in place of that block: (samples,)
        for a one-channel port, (samples, channels) for a multichannel one, or {port: array}
        for a block with several ports. Arrays of floats or integers are read in place, in
        chunks (no copy). ``sample_rate_hz``: the arrays' rate (one for all, or {block: rate});
        by default the replaced block's own. ``time``: timestamps in seconds (an irregular
        stream), one array or {block: array}. ``units``: {"block.port": unit} (or one unit);
        ``channels``: channel names of multichannel inputs (default x, y, z).
        ``outputs``: streams to return, "block.port" (or "block" for its only output).

        Raises GraphError before anything runs, RunError if the run fails, KeyboardInterrupt
        on Ctrl-C; a failed run leaves the graph's output files as they were."""
        requests, kept = _input_requests(inputs or {}, sample_rate_hz, time, units, channels)
        result = Result(_native.run(self._source, requests, list(outputs)))
        del kept
        return result

    def open(self, inputs: Mapping[str, Any], outputs: Sequence[str] = (),
             sample_rate_hz: Any = None, timed: bool = False, units: Any = None,
             channels: Any = None) -> "Stream":
        """Starts the graph on data pushed piece by piece (a live feed, or a recording too long
        for memory): ``inputs`` {source block: channel count, or {port: channel count}}, where
        a count of 1 is a one-channel port; ``timed``: each push carries timestamps."""
        requests = []
        for block, shape in inputs.items():
            ports = shape if isinstance(shape, Mapping) else {"": shape}
            reqs = [_port_request(block, port, None if int(c) == 1 else int(c), units,
                                  channels, list(inputs)) for port, c in ports.items()]
            rate = _checked_rate(_per_block(sample_rate_hz, block, list(inputs),
                                            "sample_rate_hz"), block)
            requests.append({"block": block, "ports": _scalar_ports_first(reqs),
                             "time": np.zeros(0) if timed else None,
                             "sample_rate_hz": rate, "start_time_s": 0.0})
        return Stream(_native.Stream(self._source, requests, list(outputs)),
                      [(r["block"], [p["name"] for p in r["ports"]]) for r in requests], timed)

    def iterate(self, chunks: Iterable[Any], inputs: Mapping[str, Any],
                outputs: Sequence[str] = (), **options: Any) -> Iterator[Result]:
        """Runs the graph over an iterable of input chunks (each what Stream.push takes) and
        yields, after each, what the graph computed from it; the last Result carries the
        figures. Memory is bounded by the chunk size, whatever the length."""
        with self.open(inputs, outputs, **options) as stream:
            for chunk in chunks:
                if isinstance(chunk, tuple):
                    stream.push(chunk[0], time=chunk[1])
                else:
                    stream.push(chunk)
                yield stream.pull()
            yield stream.close()


class Stream:
    """A graph running on pushed data (Graph.open). push() queues samples, pull() returns what
    the graph computed from everything pushed so far, close() ends the inputs and returns the
    rest with the figures. Use it in a ``with`` block, or close it."""

    def __init__(self, native: "_native.Stream", inputs: List[tuple], timed: bool):
        self._native = native
        self._inputs = inputs
        self._timed = timed
        self._closed = False

    def push(self, data: Any = None, time: Any = None, **by_block: Any) -> None:
        """Queues samples: ``push(array)`` for a graph with one input, ``push({"src": array})``
        or ``push(src=array)``; an input with several ports takes {port: array}. With
        ``timed``, ``time`` gives their timestamps (one array, or {block: array})."""
        given = dict(by_block)
        if data is not None:
            if isinstance(data, Mapping) and set(data) <= {b for b, _ in self._inputs}:
                given.update(data)
            elif len(self._inputs) == 1:
                given[self._inputs[0][0]] = data
            else:
                raise ValueError("the stream has several inputs: push({block: array, ...})")
        chunks = []
        for block, ports in self._inputs:
            if block not in given:
                chunks.append(([], None))
                continue
            arrays = _port_arrays(block, given[block])
            if ports == [""]:  # one port, named by the graph: one array
                if len(arrays) != 1:
                    raise ValueError(f"push: '{block}' has one port; give one array")
                ordered = list(arrays.values())
            elif set(arrays) != set(ports):
                raise ValueError(f"push: '{block}' has ports {ports}, got {list(arrays)}")
            else:
                ordered = [arrays[p] for p in ports]
            t = _per_block(time, block, [b for b, _ in self._inputs], "time")
            if self._timed:
                if t is None:
                    raise ValueError(f"push: the stream is timed; give time= for '{block}'")
                t = _checked_time(t, block, len(ordered[0]))
            chunks.append((ordered, t))
        self._native.push(chunks)

    def pull(self) -> Result:
        """Everything the graph computed since the last pull, once it has taken in every pushed
        sample (blocks that hold samples back, such as decimators, keep them until more come)."""
        return Result({"outputs": self._native.pull()})

    def close(self) -> Result:
        """Ends the inputs, waits for the graph to finish; returns the rest and the figures."""
        self._closed = True
        return Result(self._native.close())

    def __enter__(self) -> "Stream":
        return self

    def __exit__(self, *exc: Any) -> None:
        if not self._closed:
            self._closed = True
            if exc[0] is None:
                self._native.close()
        self._native = None
