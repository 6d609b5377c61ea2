# The package under test is the build tree's (PYTHONPATH), next to the command of the same build.
import os
import pathlib
import subprocess

import numpy as np
import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("SENSORFLOW_SOURCE_DIR",
                                         pathlib.Path(__file__).resolve().parents[2]))
CLI = os.environ.get("SENSORFLOW_CLI", str(SOURCE_DIR / "build" / "bin" / "sensorflow"))


@pytest.fixture
def source_dir():
    return SOURCE_DIR


@pytest.fixture
def run_cli():
    def run(*args, cwd=None):
        done = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, cwd=cwd)
        assert done.returncode == 0, done.stderr
        return done
    return run


def read_csv(path):
    """A csv_sink file as {column: array} (its numbers are shortest round-trip decimals)."""
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, k] for k, name in enumerate(header)}


@pytest.fixture(autouse=True)
def in_temporary_folder(tmp_path, monkeypatch):
    """Graphs write their files into the working folder unless told otherwise."""
    monkeypatch.chdir(tmp_path)
