#!/usr/bin/env bash
# The gyro correction chain in one command (graphs/gyro/README.md): thermal calibration,
# identification at rest, correction of the paper's step test (with the adaptive EKF and the
# Kalman filter beside the paper's EKF), the RTS smoother over it, figures and the metrics table.
#
#   scripts/gyro/run.sh [--quick] [--seed N] OUTDIR [-- extra arguments for correct.toml]
#
#   --quick   a shortened scenario (2 min ramps, 10 min at rest, a 60 s test with the step at
#             30 s, metrics windows of 5 s): seconds instead of the full run's half a minute
#   --seed N  noise seed of the corrected test recording (default 1)
#
# Everything is written to OUTDIR: the calibration and model files, the CSVs, the metrics JSON
# files and the figures (PNG and SVG). The sensorflow binary is $SENSORFLOW, or build/bin/sensorflow
# in this repository; the figures need Debian's python3-matplotlib ($PYTHON, default
# /usr/bin/python3) and are skipped, with a message, when it is missing.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
sf=${SENSORFLOW:-$repo/build/bin/sensorflow}
python=${PYTHON:-/usr/bin/python3}
graphs=$repo/graphs/gyro

usage() {
  echo "usage: $0 [--quick] [--seed N] OUTDIR [-- extra arguments for correct.toml]" >&2
  exit 2
}

quick=false
seed=1
out=
while [[ $# -gt 0 ]]; do
  case $1 in
    --quick) quick=true ;;
    --seed)
      [[ $# -ge 2 ]] || usage
      seed=$2
      shift
      ;;
    --) shift; break ;;
    -*) usage ;;
    *)
      [[ -z $out ]] || usage
      out=$1
      ;;
  esac
  shift
done
[[ -n $out ]] || usage
extra=("$@")
[[ -x $sf ]] || { echo "$0: no sensorflow binary at $sf (build first, or set SENSORFLOW)" >&2; exit 2; }
mkdir -p "$out"
out=$(cd "$out" && pwd)

calibrate_args=()
identify_args=()
identify_bootstrap=()
smooth_args=()
correct_args=(--set "gyro.seed=$seed")
if $quick; then
  calibrate_args=(--set rest.ramp_s=120 --set table.ramp_s=120 --set table.step_time_s=120)
  identify_args=(--set gyro.duration_s=600)
  identify_bootstrap=(--set allan.bootstrap=10)
  correct_args+=(--set gyro.duration_s=60 --set gyro.step_time_s=30)
  for m in raw_metrics lowpass_metrics thermal_metrics ekf_metrics adaptive_metrics kf_metrics; do
    correct_args+=(--set "$m.window_s=5" --set "$m.transient_s=5" --set "$m.lead_s=5"
                   --set "$m.min_static_s=10" --set "$m.step_window_s=10")
  done
  smooth_args=(--set smoother_metrics.window_s=5 --set smoother_metrics.transient_s=5
               --set smoother_metrics.lead_s=5 --set smoother_metrics.min_static_s=10
               --set smoother_metrics.step_window_s=10)
fi

# Runs one graph into OUTDIR, its log beside; prints the log's lines matching $2.
step() {
  local name=$1 show=$2
  shift 2
  echo "== $name"
  if ! "$sf" run "$@" --out "$out" >"$out/$name.log" 2>&1; then
    cat "$out/$name.log" >&2
    echo "$0: $name failed (log: $out/$name.log)" >&2
    exit 1
  fi
  grep -E "$show" "$out/$name.log" || true
}

step calibrate '^polyfit:|^(offset|scale)_fit\.(offset|sensitivity)_[0-9] ' \
  "$graphs/calibrate.toml" "${calibrate_args[@]}"
step identify "^arma_fit '[a-z]+': (ARMA\(.*by|residuals)|^allan '[a-z]+': [a-z_]+ (=|sigma)" \
  "$graphs/identify.toml" "${identify_args[@]}" "${identify_bootstrap[@]}" \
  --set "thermal.calibration=$out/gyro_calibration.toml" \
  --set "thermal_fast.calibration=$out/gyro_calibration.toml" \
  --set "thermal_unfiltered.calibration=$out/gyro_calibration.toml"
step identify_ml "^model_fit '[a-z_]+': (the |log L|[a-z_.]+ = )" \
  "$graphs/identify_ml.toml" "${identify_args[@]}" \
  --set "thermal.calibration=$out/gyro_calibration.toml" \
  --set "noise_fit.start_file=$out/gyro_allan_model.toml"
step correct '^wrote ' "$graphs/correct.toml" "${correct_args[@]}" \
  --set "thermal.calibration=$out/gyro_calibration.toml" \
  --set "thermal_fast.calibration=$out/gyro_calibration.toml" \
  --set "thermal_unfiltered.calibration=$out/gyro_calibration.toml" \
  --include "$out/gyro_offset_model.toml" --include "$out/gyro_adaptive_model.toml" "${extra[@]}"
step smooth '^wrote ' "$graphs/smooth.toml" "${smooth_args[@]}" \
  --set "rate.path=$out/gyro_corrected.csv" --set "truth.path=$out/gyro_corrected.csv"

echo "== figures"
if ! command -v "$python" >/dev/null; then
  echo "no $python (Debian: apt-get install python3-matplotlib): no figures and no table," \
       "the metrics are in the JSON files"
elif "$python" -c "import matplotlib" 2>/dev/null; then
  "$python" "$repo/scripts/gyro/figures.py" "$out"
else
  echo "matplotlib is missing ($python; Debian: apt-get install python3-matplotlib):" \
       "figures skipped"
  "$python" "$repo/scripts/gyro/figures.py" "$out" --table-only
fi
echo "outputs in $out:"
echo "  metrics: raw_metrics.json lowpass_metrics.json thermal_metrics.json ekf_metrics.json"
echo "           adaptive_metrics.json kf_metrics.json smoother_metrics.json"
echo "  data:    gyro_corrected.csv gyro_smoothed.csv gyro_allan.csv; calibration" \
     "gyro_calibration.toml, offset models gyro_offset_model.toml gyro_adaptive_model.toml"
if [[ -f $out/correction.png ]]; then
  echo "  figures: correction.png beyond.png offset.png allan.png (and .svg)"
fi
