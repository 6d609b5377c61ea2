#!/usr/bin/env bash
# Sets everything up and runs the main job on the embedded default: the gyro correction chain of
# graphs/gyro/README.md on the simulated gyro (the paper's 35 min step test; nothing to download):
# calibrate -> identify -> correct (paper EKF, adaptive EKF, Kalman filter) -> RTS smoother ->
# metrics table and figures. Outputs go to ./sensorflow-out/ (or $SENSORFLOW_OUT).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
out=${SENSORFLOW_OUT:-$PWD/sensorflow-out}
SENSORFLOW="$root/build/bin/sensorflow" "$root/scripts/gyro/run.sh" "$out"
