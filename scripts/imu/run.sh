#!/usr/bin/env bash
# The 3-axis IMU walk-through in one command (graphs/imu/README.md): the gyro axis signs from
# the data, the accelerometer's calibration and its check at rest, the magnetometer's calibration
# and its check, the magnetometer turned into the accelerometer's axes, the attitude and the
# heading through roll and tilt, the two turns about z, the gyro scale factors checked on the four
# turns, and the figures.
#
#   scripts/imu/run.sh OUTDIR
#
# Everything is written to OUTDIR (the magnetometer calibration, the CSVs, attitude.png and
# magnetometer.png). The sensorflow binary is $SENSORFLOW, or build/bin/sensorflow in this
# repository; the figures need Debian's python3-matplotlib ($PYTHON, default /usr/bin/python3)
# and are skipped, with a message, when it is missing.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
sf=${SENSORFLOW:-$repo/build/bin/sensorflow}
python=${PYTHON:-/usr/bin/python3}
graphs=$repo/graphs/imu

[[ $# -eq 1 ]] || { echo "usage: $0 OUTDIR" >&2; exit 2; }
out=$1
mkdir -p "$out"

run() { # graph, then extra arguments; the report goes to OUTDIR/NAME.log
  local name=$1
  shift
  echo "== $name"
  "$sf" run "$graphs/$name.toml" --out "$out" "$@" >"$out/$name.log" 2>&1
  grep -E "gyro signs|sphere_fit|gyro_scale_fit|field_alignment_fit|final_value|yaw_stats.max|^yaw_.*\.(first|last)|^(before|after)\.(mean|std)" \
    "$out/$name.log" || true
}

run axis_signs
run accelerometer_fit
for r in static-x-forward-z-up static-x-up-z-forward static-y-down-z-forward static-10min; do
  echo "== accelerometer_check.toml on $r"
  "$sf" run "$graphs/accelerometer_check.toml" --out "$out" \
    --set "correct.calibration=$out/accel_calibration.toml" \
    --set "src.path=$repo/data/mpu6050/$r.csv" --set "out.path=accel_norm-$r.csv" \
    >"$out/accelerometer_check-$r.log" 2>&1
  grep -E "^(before|after)\.mean" "$out/accelerometer_check-$r.log" | sed "s/^/$r: |a| /" || true
done
run magnetometer_fit
run magnetometer_check --set "correct.calibration=$out/mag_calibration.toml"
run magnetometer_alignment --set "accel_calibration.calibration=$out/accel_calibration.toml" \
  --set "fit.calibration=$out/mag_calibration.toml"
run attitude --set "accel_calibration.calibration=$out/accel_calibration.toml"
run heading --set "accel_calibration.calibration=$out/accel_calibration.toml" \
  --set "mag_body.calibration=$out/mag_alignment.toml"
run turn_z
run gyro_scale_fit --set "accel_calibration.calibration=$out/accel_calibration.toml"
run imu_chain --set "accel_calibration.calibration=$out/accel_calibration.toml" \
  --set "gyro_scale.calibration=$out/gyro_scale.toml"
for r in z x-forward x-up y-left; do
  echo "== turn.toml on rotate-2x360-ccw-$r"
  "$sf" run "$graphs/turn.toml" --out "$out" --set "scale.calibration=$out/gyro_scale.toml" \
    --set "src.path=$repo/data/mpu6050/rotate-2x360-ccw-$r.csv" >"$out/turn-$r.log" 2>&1
  grep -E "final_value" "$out/turn-$r.log" || true
done

if "$python" -c "import matplotlib, numpy" 2>/dev/null; then
  "$python" "$repo/scripts/imu/figures.py" "$out"
else
  echo "figures skipped: $python has no matplotlib (Debian: python3-matplotlib)"
fi
