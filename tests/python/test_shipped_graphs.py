# Every shipped graph is checked from Python exactly as the command checks it: the same verdict,
# and the same located errors (a graph that needs another's output first says so in both).
import subprocess

import pytest
import sensorflow as sf
from conftest import CLI, SOURCE_DIR

GRAPHS = sorted((SOURCE_DIR / "graphs").rglob("*.toml"))


@pytest.mark.parametrize("graph", GRAPHS, ids=lambda p: str(p.relative_to(SOURCE_DIR)))
def test_validates_as_the_command_does(graph):
    cli = subprocess.run([CLI, "validate", str(graph)], capture_output=True, text=True)
    try:
        sf.Graph.load(graph).validate()
        python_errors = ""
    except sf.GraphError as e:
        python_errors = str(e)
    assert (cli.returncode == 0) == (python_errors == "")
    if python_errors:
        assert python_errors in cli.stderr
