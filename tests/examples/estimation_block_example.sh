#!/usr/bin/env bash
# The walk-through of examples/estimation_block/README.md, step by step: install this build to a
# temporary prefix, build the `tilt_ekf` plugin (an EKF written with the SDK's estimation library)
# against that installation, run its graph, a simulated tumble test with a known angle and known
# sensor offsets, and check the estimates against that truth. Also: the same output for another
# chunk size, the NIS figure catching understated noise, and two configuration errors.
#
#   estimation_block_example.sh <build dir> <source dir> <cmake> [<c++ compiler>] [<config>]
#
# Needs a complete build (ctest runs after `cmake --build`, as in CI).
set -euo pipefail

# Arguments, the temporary folder, fail/step/run/check/figure, install_sdk and build_example.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
example=$source_dir/examples/estimation_block

install_sdk ramp constant sine white_noise add subtract stats csv_sink
build_example "$example" tilt_ekf
export SENSORFLOW_PLUGIN_PATH=$plugin_dir

step "describe the block"
run "sensorflow describe tilt_ekf" "$sensorflow" describe tilt_ekf
expect_in_log "rate \[deg/s\]" "describe tilt_ekf (the gyro input's required unit)"
expect_in_log "accel \[m/s^2\]" "describe tilt_ekf (the accelerometer input's required unit)"
expect_in_log "gyro_noise_density (real, deg/s/sqrt(Hz)) = 0.005" "describe tilt_ekf (a density)"
expect_in_log "limits: 9.7 <= gravity <= 9.9" "describe tilt_ekf (the limits of gravity)"

step "run the example graph"
out=$work/out
run "sensorflow run examples/estimation_block/graph.toml" \
  "$sensorflow" run "$example/graph.toml" --out "$out"
cat "$log"

# The graph simulates a gyro offset of 0.3 deg/s and an accelerometer offset of 0.2 m/s^2. Three
# turns make both well observed (reported std below 1e-3): the estimates must be within 0.01 of the
# truth, and within 4 of their own reported standard deviations, or the filter's covariance lies.
for name in gyro_bias:0.3 accel_bias:0.2; do
  key=${name%%:*}
  truth=${name##*:}
  v=$(figure "tilt\.$key")
  sd=$(figure "tilt\.${key}_std")
  check 'v - t < 0.01 && t - v < 0.01' "tilt.$key = $v, the simulated offset is $truth" \
    -v v="$v" -v t="$truth"
  check '(v - t) * (v - t) < 16 * sd * sd && sd > 0' \
    "tilt.$key = $v is more than 4 reported std ($sd) from the simulated $truth" \
    -v v="$v" -v t="$truth" -v sd="$sd"
done
expect_in_log "tilt.gyro_bias = [^ ]* deg/s$" "the unit of the gyro offset figure"
expect_in_log "tilt.accel_bias = [^ ]* m/s^2$" "the unit of the accelerometer offset figure"
# With the noise figures of the simulated sensors, the normalised innovation squared averages 1;
# over 12000 samples its mean has a std of sqrt(2 / 12000) = 0.013.
nis=$(figure "tilt\.nis_mean")
check 'n > 0.9 && n < 1.1' "tilt.nis_mean = $nis, expected about 1 (consistent noise figures)" -v n="$nis"
count=$(figure "error_stats\.count")
check 'c == 12000' "error_stats.count = $count, expected 12000 (120 s at 100 Hz)" -v c="$count"

csv=$out/tilt.csv
[[ -s $csv ]] || fail "no output $csv"
[[ -s $out/angle_error_stats.json ]] || fail "no output $out/angle_error_stats.json"
head -n 1 "$csv" | grep -q '^time_s,angle,true_angle,angle_error,angle_std,gyro_bias,accel_bias$' ||
  fail "tilt.csv header: $(head -n 1 "$csv")"
rows=$(($(wc -l <"$csv") - 1))
[[ $rows -eq 12000 ]] || fail "tilt.csv has $rows rows, expected 12000 (120 s at 100 Hz)"

# After the first 20 s (the offsets are then known to a few percent), the angle error, computed
# here from the estimate and the table's true angle, must stay below 0.1 deg (RMS below 0.03 deg);
# the accelerometer alone would be off by 0.2 / 9.81 rad = 1.2 deg near level, the gyro alone by
# 0.3 deg/s x t. Its RMS in units of the reported angle_std must be of order 1.
read -r settled rms max rms_z last_angle < <(awk -F, '
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  { last = $col["angle"] }
  $col["time_s"] >= 20 {
    e = $col["angle"] - $col["true_angle"]
    n++; se += e * e; z = e / $col["angle_std"]; sz += z * z
    if (e < 0) e = -e
    if (e > mx) mx = e
  }
  END { printf "%d %.6g %.6g %.6g %.6g\n", n, sqrt(se / n), mx, sqrt(sz / n), last }' "$csv")
echo "after 20 s: $settled samples, angle error RMS $rms deg, max $max deg, RMS/std $rms_z;" \
  "final angle $last_angle deg (true 1079.91)"
check 's == 10000' "$settled samples after 20 s, expected 10000" -v s="$settled"
check 'r < 0.03' "angle error RMS after 20 s = $rms deg, expected below 0.03 deg" -v r="$rms"
check 'm < 0.1' "largest angle error after 20 s = $max deg, expected below 0.1 deg" -v m="$max"
check 'z > 0.3 && z < 2' "angle error RMS / angle_std after 20 s = $rms_z, expected of order 1" \
  -v z="$rms_z"
# Three turns less one sample: 9 deg/s x 119.99 s.
check 'a > 1079.8 && a < 1080.0' "final angle $last_angle deg, expected 1079.91 (not wrapped)" \
  -v a="$last_angle"

step "the same output with chunks of 7 samples (the block's state carries over chunks)"
run "run with graph.chunk_size=7" \
  "$sensorflow" run "$example/graph.toml" --out "$work/out7" --set graph.chunk_size=7
cmp -s "$csv" "$work/out7/tilt.csv" || fail "tilt.csv differs between chunk sizes 4096 and 7"

step "understated accelerometer noise shows in the NIS"
run "run with tilt.accel_noise_density=0.0005 (4x too small)" \
  "$sensorflow" run "$example/graph.toml" --out "$work/out-low" --set tilt.accel_noise_density=0.0005
low_nis=$(figure "tilt\.nis_mean")
echo "tilt.nis_mean = $low_nis with a 4x understated accelerometer noise"
check 'n > 5' "tilt.nis_mean = $low_nis with a 4x understated noise, expected far above 1" \
  -v n="$low_nis"

step "a start angle near 90 deg is reported at initial_angle_std in the graph file"
sed 's/^initial_angle = 0\.0$/initial_angle = 80.0/' "$example/graph.toml" >"$work/bad.toml"
grep -q '^initial_angle = 80.0$' "$work/bad.toml" ||
  fail "could not write the bad graph (initial_angle line changed?)"
std_line=$(grep -n '^initial_angle_std = ' "$work/bad.toml" | cut -d: -f1)
run_invalid "validate of a graph with initial_angle = 80" "$sensorflow" validate "$work/bad.toml"
expect_in_log "bad.toml:$std_line:" "the error's location (line $std_line of the graph)"
expect_in_log "reaches +-90 deg" "the error's message"

step "a gyro in rad/s is refused by the input's unit"
run_invalid "validate with the gyro in rad/s" "$sensorflow" validate "$example/graph.toml" \
  --set table_rate.unit=rad/s --set gyro_error.unit=rad/s
expect_in_log "'tilt.rate' expects deg/s" "the unit mismatch at the gyro input"

echo "estimation block example: all steps passed"
