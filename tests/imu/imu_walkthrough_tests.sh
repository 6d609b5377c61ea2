#!/usr/bin/env bash
# The 3-axis IMU walk-through end to end, as a user runs it (graphs/imu/README.md):
# scripts/imu/run.sh OUTDIR, then
#   1. every graph ran and printed the README's figures (gyro signs -x -y z, the magnetometer's
#      norm spread below 1 %, the two turns);
#   2. the figures are PNG files whose printed data ranges follow the data (skipped, with a
#      message, only when matplotlib is missing);
#   3. a wrong axis convention fails the sign check with the fix in the message.
#
#   bash tests/imu/imu_walkthrough_tests.sh path/to/sensorflow [repository root]
set -uo pipefail
sf=$(realpath "$1")
repo=$(realpath "${2:-$(dirname "$0")/../..}")
python=${PYTHON:-/usr/bin/python3}
[[ -x $python ]] || python=$(command -v python3 || true)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export SENSORFLOW=$sf PYTHON=$python
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

"$repo/scripts/imu/run.sh" "$work/out" >"$work/run.log" 2>&1 || { cat "$work/run.log"; fail "run.sh failed"; }
grep -q "gyro signs that fit the accelerometer: \[-x -y z\]" "$work/run.log" || fail "sign check"
grep -q "written to $work/out/mag_calibration.toml" "$work/run.log" || fail "magnetometer fit"
before=$(grep -oP '^before\.std = \K\S+' "$work/run.log"); bm=$(grep -oP '^before\.mean = \K\S+' "$work/run.log")
after=$(grep -oP '^after\.std = \K\S+' "$work/run.log"); am=$(grep -oP '^after\.mean = \K\S+' "$work/run.log")
awk -v b="$before" -v bm="$bm" -v a="$after" -v am="$am" \
  'BEGIN { exit !(b / bm > 0.13 && a / am < 0.01) }' || fail "norm spread $before/$bm -> $after/$am"
grep -q "^angle\[z\].final_value = 706\.2" "$work/run.log" || fail "integrated turn"
grep -q "^angle\[x\].final_value = 715\.8" "$work/out/turn-x-forward.log" || fail "calibrated x turn"
grep -q "^angle\[y\].final_value = -720\.7" "$work/out/turn-y-left.log" || fail "calibrated y turn"
for r in static-x-forward-z-up static-x-up-z-forward static-y-down-z-forward static-10min; do
  am=$(grep -oP '^after\.mean = \K\S+' "$work/out/accelerometer_check-$r.log")
  awk -v a="$am" 'BEGIN { exit !(a > 0.995 && a < 1.005) }' || fail "|a| at rest on $r: $am"
done
grep -q "field_alignment_fit: 98 static windows; the magnetometer turned by 5\.9" "$work/run.log" || fail "magnetometer alignment"
grep -q "^yaw_gyro_only.last = 2\.2" "$work/run.log" || fail "heading of the gyro alone"
for f in attitude.csv heading.csv imu_chain.csv mag_corrected.csv; do [[ -s $work/out/$f ]] || fail "$f missing"; done

if "$python" -c "import matplotlib, numpy" 2>/dev/null; then
  for f in attitude.png magnetometer.png accelerometer.png heading.png; do
    [[ $(head -c 8 "$work/out/$f" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || fail "$f is not a PNG"
  done
  grep -q "^calibrated |m|: 0\.52" "$work/run.log" || fail "figure data range of |m|"
  grep -q "^ekf pitch: -89\." "$work/run.log" || fail "figure data range of the EKF's pitch"
else
  echo "figures not checked: $python has no matplotlib"
fi

"$sf" run "$repo/graphs/imu/axis_signs.toml" --set 'check.expect=["-x", "y", "z"]' >"$work/wrong.log" 2>&1
status=$?
[[ $status -ne 0 ]] || fail "a wrong axis convention passed"
grep -q "do not fit this recording" "$work/wrong.log" || fail "wrong convention message: $(cat "$work/wrong.log")"

((failures == 0)) && echo "imu walk-through: all checks passed"
exit $((failures > 0))
