#!/usr/bin/env bash
# Sets everything up and runs the main job on the embedded default (simulated data, nothing to
# download). Outputs go to ./sensorflow-out/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
out=${SENSORFLOW_OUT:-$PWD/sensorflow-out}
"$root/build/bin/sensorflow" run "$root/graphs/demo/noisy_sine.toml" --out "$out"
echo "outputs are in $out"
