#!/usr/bin/env bash
# Installs the build into a temporary prefix and imports the package from it in a clean
# environment (no build tree on any path), running a graph through an installed plugin.
set -euo pipefail
build=$1 python=$2 pythondir=$3
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" >/dev/null
cd "$prefix"
env -i PATH=/usr/bin:/bin PYTHONPATH="$prefix/$pythondir" "$python" -c '
import numpy as np, sensorflow as sf
assert sf.__file__.startswith("'"$prefix"'"), sf.__file__
assert not sf.plugins()["failed"], sf.plugins()["failed"]
assert "butterworth" in sf.blocks()
g = sf.Graph.from_toml("""
[graph]
connections = ["src -> lp -> out"]
[blocks.src]
type = "csv_source"
path = "none.csv"
[blocks.lp]
type = "gain"
k = 3.0
[blocks.out]
type = "stats"
""")
r = g.run(inputs={"src": np.arange(10.0)}, sample_rate_hz=10.0, outputs=["lp"])
assert np.array_equal(r["lp"], 3.0 * np.arange(10.0)), r["lp"]
assert r.figures["out.mean"] == 13.5, r.figures
print("imported from", sf.__file__)
'
