# Type hints of the sensorflow package (the docstrings are in __init__.py).
import os
from typing import Any, Dict, Iterable, Iterator, List, Mapping, NamedTuple, Optional, Sequence, Union

import numpy as np

_Path = Union[str, os.PathLike]

class Diagnostic(NamedTuple):
    file: str
    line: int
    column: int
    message: str
    hint: str

class GraphError(Exception):
    diagnostics: List[Diagnostic]
    def __init__(self, message: str, diagnostics: Sequence[tuple] = ...) -> None: ...

class RunError(Exception): ...

def blocks() -> Dict[str, str]: ...
def describe(block_type: str) -> Dict[str, Any]: ...
def plugins() -> Dict[str, List[Dict[str, Any]]]: ...
def register_block(cls: type, replace: bool = ...) -> type: ...

class Result:
    outputs: Dict[str, np.ndarray]
    times: Dict[str, np.ndarray]
    streams: Dict[str, Dict[str, Any]]
    figures: Dict[str, float]
    figure_units: Dict[str, str]
    lines: List[str]
    missing: List[Dict[str, Any]]
    notes: List[str]
    source_samples: int
    def __getitem__(self, name: str) -> np.ndarray: ...

class Stream:
    def push(self, data: Any = ..., time: Any = ..., **by_block: Any) -> None: ...
    def pull(self) -> Result: ...
    def close(self) -> Result: ...
    def __enter__(self) -> Stream: ...
    def __exit__(self, *exc: Any) -> None: ...

class Graph:
    @classmethod
    def load(cls, path: _Path, set: Optional[Mapping[str, Any]] = ...,
             include: Sequence[_Path] = ..., chunk_size: Optional[int] = ...,
             out_dir: _Path = ..., strict_missing: bool = ...,
             allow_outside_out: bool = ...) -> Graph: ...
    @classmethod
    def from_toml(cls, text: str, name: str = ..., base_dir: _Path = ...,
                  **options: Any) -> Graph: ...
    def with_settings(self, set: Mapping[str, Any]) -> Graph: ...
    def validate(self, inputs: Optional[Mapping[str, Any]] = ..., outputs: Sequence[str] = ...,
                 sample_rate_hz: Any = ..., time: Any = ..., units: Any = ...,
                 channels: Any = ...) -> str: ...
    def run(self, inputs: Optional[Mapping[str, Any]] = ..., outputs: Sequence[str] = ...,
            sample_rate_hz: Any = ..., time: Any = ..., units: Any = ...,
            channels: Any = ...) -> Result: ...
    def open(self, inputs: Mapping[str, Any], outputs: Sequence[str] = ...,
             sample_rate_hz: Any = ..., timed: bool = ..., units: Any = ...,
             channels: Any = ...) -> Stream: ...
    def iterate(self, chunks: Iterable[Any], inputs: Mapping[str, Any],
                outputs: Sequence[str] = ..., **options: Any) -> Iterator[Result]: ...
