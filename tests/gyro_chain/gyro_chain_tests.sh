#!/usr/bin/env bash
# The gyro correction chain end to end, as a user runs it (graphs/gyro/README.md):
# scripts/gyro/run.sh --quick (calibrate -> identify -> correct -> figures on a 60 s test), then
#
#   1. the corrected rate's RMS error against the truth over the static windows is at least 10
#      times below the raw rate's, and the residual bias (RMS of the windows' mean errors) after
#      the temperature correction and after the EKF is below 0.01 deg/s;
#   2. the same checks flag a broken chain (the at-rest calibration, which leaves the scale
#      factor uncorrected): each assertion can fail;
#   2b. beyond the paper: the adaptive EKF attenuates at least as much as the paper's EKF at rest
#      (0.5 dB tolerance) with a rise time at least 5 times shorter, and the check fails with its
#      gate closed; the RTS smoother's RMS error around the step is below its own filter's and
#      the paper EKF's;
#   3. the figures are PNG files whose content follows the data: another noise seed changes them
#      and their printed data ranges, the same data give the same bytes (skipped, with a message,
#      only when matplotlib is missing);
#   4. the trade-off sweep (scripts/gyro/tradeoff.sh --quick) shows the trade-off: less signal
#      process noise, more attenuation and a slower step;
#   5. the blocks correct.toml, tradeoff.toml and identify.toml share have the same parameters,
#      and smooth.toml's smoother has correct.toml's Kalman filter's model.
#
#   bash tests/gyro_chain/gyro_chain_tests.sh path/to/sensorflow [repository root]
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

# A number from a metrics JSON file (one line, "key": value).
json() { grep -o "\"$2\": [^,}]*" "$1" | head -1 | sed 's/.*: //'; }
# awk's verdict on a numeric condition over named values: check 'a / b >= 10' a=1 b=2
check() {
  local expr=$1 args=()
  shift
  for a in "$@"; do args+=(-v "$a"); done
  awk "${args[@]}" "BEGIN { exit !($expr) }"
}
static_rms() { awk -v d="$(json "$1" drift_rms_estimate)" -v n="$(json "$1" noise_std_estimate)" \
  'BEGIN { printf "%.9g", sqrt(d * d + n * n) }'; }

# The chain's acceptance checks on one output folder; prints what failed, returns how many.
acceptance() {
  local out=$1 bad=0 raw ekf ratio bias
  raw=$(static_rms "$out/raw_metrics.json")
  ekf=$(static_rms "$out/ekf_metrics.json")
  ratio=$(awk -v r="$raw" -v e="$ekf" 'BEGIN { printf "%.4g", r / e }')
  echo "  static RMS error raw $raw, EKF $ekf deg/s: ratio $ratio"
  check 'w > 0' "w=$(json "$out/ekf_metrics.json" static_windows)" ||
    { echo "  no static window"; bad=$((bad + 1)); }
  check 'r >= 10' "r=$ratio" || { echo "  ratio $ratio < 10"; bad=$((bad + 1)); }
  for m in thermal ekf; do
    bias=$(json "$out/${m}_metrics.json" drift_rms_estimate)
    echo "  residual bias after $m: $bias deg/s"
    check 'b < 0.01' "b=$bias" || { echo "  $m residual bias $bias >= 0.01"; bad=$((bad + 1)); }
  done
  return "$bad"
}

# The quick scenario's arguments of correct.toml, as scripts/gyro/run.sh --quick sets them.
quick_correct=(--set gyro.duration_s=60 --set gyro.step_time_s=30)
for m in raw_metrics lowpass_metrics thermal_metrics ekf_metrics adaptive_metrics kf_metrics; do
  quick_correct+=(--set "$m.window_s=5" --set "$m.transient_s=5" --set "$m.lead_s=5"
                  --set "$m.min_static_s=10" --set "$m.step_window_s=10")
done
# A step figure of a metrics JSON file (the first step's).
step_json() { grep -o "\"$2\": [^,}]*" <(sed 's/.*"step_responses"//' "$1") | head -1 | sed 's/.*: //'; }

# The adaptive EKF's goal against the paper's EKF; prints what failed, returns how many.
adaptive_goal() {
  local out=$1 bad=0 ae ea re ra
  ae=$(json "$out/ekf_metrics.json" noise_attenuation_db)
  ea=$(json "$out/adaptive_metrics.json" noise_attenuation_db)
  re=$(step_json "$out/ekf_metrics.json" rise_time_s)
  ra=$(step_json "$out/adaptive_metrics.json" rise_time_s)
  echo "  paper EKF: $ae dB, rise $re s; adaptive EKF: $ea dB, rise $ra s"
  check 'a >= e - 0.5' "a=$ea" "e=$ae" || { echo "  adaptive attenuation $ea dB < $ae - 0.5"; bad=$((bad + 1)); }
  check 'r > 0 && e / r >= 5' "r=$ra" "e=$re" || { echo "  rise $ra s is not 5 times shorter than $re s"; bad=$((bad + 1)); }
  return "$bad"
}

has_matplotlib=false
if [[ -n $python ]] && "$python" -c "import matplotlib" 2>/dev/null; then
  has_matplotlib=true
else
  echo "SKIP (figure checks): matplotlib is missing for '${python:-python3}'" \
       "(Debian: apt-get install python3-matplotlib)"
fi

# 1. The chain, seed 1.
if ! "$repo/scripts/gyro/run.sh" --quick --seed 1 "$work/a" >"$work/a.log" 2>&1; then
  cat "$work/a.log"
  fail "scripts/gyro/run.sh --quick failed"
  echo "$failures failure(s)"
  exit 1
fi
for f in gyro_calibration.toml gyro_offset_calibration.toml gyro_offset_model.toml \
         gyro_adaptive_model.toml gyro_allan.csv gyro_corrected.csv gyro_smoothed.csv \
         raw_metrics.json lowpass_metrics.json thermal_metrics.json ekf_metrics.json \
         adaptive_metrics.json kf_metrics.json smoother_metrics.json gyro_noise_model.toml; do
  [[ -s $work/a/$f ]] || fail "run.sh wrote no $f"
done
# The noise model by maximum likelihood from the Allan fit's start: which one, and why.
grep -qE "model_fit 'noise_fit': the (fitted model is written|start model is kept)" "$work/a/identify_ml.log" \
  || fail "identify_ml did not say which noise model it wrote"
grep -q '^\[blocks.ekf.model\]' "$work/a/gyro_noise_model.toml" || fail "gyro_noise_model.toml is not the EKF's model"
grep -q '^sensitivity = \[' "$work/a/gyro_calibration.toml" || fail "the rate-table calibration has no sensitivity"
grep -q '^sensitivity = ' "$work/a/gyro_offset_calibration.toml" && fail "the at-rest calibration claims a sensitivity"
grep -q 'type = "arma"' "$work/a/gyro_offset_model.toml" || fail "the offset model is not an arma component"
grep -q '^\[blocks.adaptive.model\]' "$work/a/gyro_adaptive_model.toml" || fail "gyro_adaptive_model.toml is not the adaptive EKF's model"
echo "chain (seed 1):"
acceptance "$work/a" || fail "the chain misses its acceptance checks"

# 2. The checks can fail: the offset-only calibration leaves the 0.5 % scale error (0.5 deg/s
# after the step) in the corrected rate.
"$sf" run "$repo/graphs/gyro/correct.toml" --out "$work/broken" "${quick_correct[@]}" \
  --set "thermal.calibration=$work/a/gyro_offset_calibration.toml" \
  --include "$work/a/gyro_offset_model.toml" --include "$work/a/gyro_adaptive_model.toml" \
  >"$work/broken.log" 2>&1 || fail "correct.toml (at-rest calibration) failed"
echo "chain with the at-rest calibration (must fail the checks):"
acceptance "$work/broken" >"$work/broken.check"
bad=$?
cat "$work/broken.check"
# ratio, thermal bias and EKF bias must all be flagged
[[ $bad -ge 3 ]] || fail "the checks flag only $bad of 3 problems of the broken chain"

# 2b. Beyond the paper: the adaptive EKF, and the smoother against the filters.
echo "adaptive EKF (seed 1):"
adaptive_goal "$work/a" || fail "the adaptive EKF misses its goal"
"$sf" run "$repo/graphs/gyro/correct.toml" --out "$work/closed" "${quick_correct[@]}" \
  --set "thermal_fast.calibration=$work/a/gyro_calibration.toml" \
  --set adaptive.adaptive_gate=0 --include "$work/a/gyro_adaptive_model.toml" \
  >"$work/closed.log" 2>&1 || fail "correct.toml (gate closed) failed"
echo "adaptive EKF with its gate closed (must miss the rise-time goal):"
adaptive_goal "$work/closed" && fail "the adaptive goal is met with the gate closed"
sm=$(step_json "$work/a/smoother_metrics.json" rms_error)
kf=$(step_json "$work/a/kf_metrics.json" rms_error)
ekf=$(step_json "$work/a/ekf_metrics.json" rms_error)
echo "RMS error around the step: smoother $sm, its filter $kf, paper EKF $ekf deg/s"
check 's > 0 && s < k && s < e' "s=$sm" "k=$kf" "e=$ekf" ||
  fail "the smoother's step error $sm is not below the filter's $kf and the EKF's $ekf"
check 'x >= y' "x=$(json "$work/a/smoother_metrics.json" noise_attenuation_db)" \
  "y=$(json "$work/a/kf_metrics.json" noise_attenuation_db)" ||
  fail "the smoother attenuates less than its filter"

# 3. Figures.
if $has_matplotlib; then
  for f in correction beyond offset allan; do
    png=$work/a/$f.png
    if [[ ! -s $png ]]; then
      fail "no $f.png"
    elif [[ $(head -c 8 "$png" | od -An -tx1 | tr -d ' \n') != 89504e470d0a1a0a ]]; then
      fail "$f.png is not a PNG"
    elif [[ $(stat -c %s "$png") -lt 20000 ]]; then
      fail "$f.png is only $(stat -c %s "$png") bytes"
    fi
    [[ -s $work/a/$f.svg ]] || fail "no $f.svg"
  done
  # Same data, same figures (so that the next comparison means something).
  mkdir -p "$work/a2"
  cp "$work/a"/*.json "$work/a"/*.csv "$work/a"/*.toml "$work/a2/"
  "$python" "$repo/scripts/gyro/figures.py" "$work/a2" >"$work/a2.log" 2>&1 || fail "figures.py failed on a copy"
  for f in correction beyond offset allan; do
    cmp -s "$work/a/$f.png" "$work/a2/$f.png" || fail "$f.png differs between two runs on the same data"
  done
  # Another seed: other data, other figures and printed ranges.
  "$repo/scripts/gyro/run.sh" --quick --seed 2 "$work/b" >"$work/b.log" 2>&1 || fail "run.sh --seed 2 failed"
  for f in correction beyond offset; do
    cmp -s "$work/a/$f.png" "$work/b/$f.png" && fail "$f.png is the same for seeds 1 and 2"
  done
  ranges_a=$(grep -E '^  (raw|corrected|raw - true_rate): ' "$work/a.log")
  ranges_b=$(grep -E '^  (raw|corrected|raw - true_rate): ' "$work/b.log")
  [[ -n $ranges_a ]] || fail "figures.py printed no data ranges"
  [[ $ranges_a != "$ranges_b" ]] || fail "the printed data ranges are the same for seeds 1 and 2"
  grep -q "their sum matches model_deviation within" "$work/a.log" || fail "the Allan terms were not drawn"
  echo "figures: PNGs written; seed 2 changes them and their ranges; same data, same bytes"
fi

# 4. The trade-off.
if "$repo/scripts/gyro/tradeoff.sh" --quick "$work/a" >"$work/tradeoff.log" 2>&1; then
  csv=$work/a/tradeoff.csv
  rows=$(($(wc -l <"$csv") - 1))
  [[ $rows -eq 33 ]] || fail "tradeoff.csv has $rows rows, not 5 x 5 + 8 = 33"
  # At R = 1e-6: q = 1e-7 attenuates more and rises slower than q = 1e-5.
  pick() { awk -F, -v q="$1" -v c="$2" '$1 == "ekf" && $3 == "1e-6" && $4 == q { print $c }' "$csv"; }
  check 'a > b + 1 && r > 1.5 * s' "a=$(pick 1e-7 5)" "b=$(pick 1e-5 5)" "r=$(pick 1e-7 6)" "s=$(pick 1e-5 6)" ||
    fail "no trade-off: q 1e-7 gives $(pick 1e-7 5) dB, rise $(pick 1e-7 6) s; q 1e-5 $(pick 1e-5 5) dB, $(pick 1e-5 6) s"
  finite=$(awk -F, 'NR > 1 && $5 != "" && $5 != "nan" && $6 != "" { n++ } END { print n + 0 }' "$csv")
  [[ $finite -ge 30 ]] || fail "only $finite trade-off rows have an attenuation and a rise time"
  if $has_matplotlib; then
    [[ -s $work/a/tradeoff.png ]] || fail "no tradeoff.png"
  fi
  echo "trade-off: $rows runs"
else
  cat "$work/tradeoff.log"
  fail "scripts/gyro/tradeoff.sh --quick failed"
fi

# 5. Shared blocks, shared parameters (the dry-run plan, every default filled in).
params() {  # the parameter lines of one block in a dry-run plan: graph, block, extra arguments
  "$sf" run "$1" --dry-run "${@:3}" 2>&1 | awk -v b="$2" '
    /^  [0-9]+\. / { inside = ($2 == b) ; next }
    inside && /^       [a-z_]+ = / && $1 != "outputs" { print }'
}
for b in lp temperature_lp thermal ekf; do
  c=$(params "$repo/graphs/gyro/correct.toml" "$b")
  t=$(params "$repo/graphs/gyro/tradeoff.toml" "$b")
  [[ -n $c ]] || fail "no parameters of $b in correct.toml's plan"
  [[ $c == "$t" ]] || fail "$b differs between correct.toml and tradeoff.toml: $(diff <(echo "$c") <(echo "$t"))"
  if [[ $b != ekf ]]; then
    i=$(params "$repo/graphs/gyro/identify.toml" "$b")
    [[ $c == "$i" ]] || fail "$b differs between correct.toml and identify.toml: $(diff <(echo "$c") <(echo "$i"))"
  fi
done
for b in lp_fast thermal_fast thermal_unfiltered; do
  c=$(params "$repo/graphs/gyro/correct.toml" "$b")
  i=$(params "$repo/graphs/gyro/identify.toml" "$b")
  [[ -n $c && $c == "$i" ]] || fail "$b differs between correct.toml and identify.toml: $(diff <(echo "$c") <(echo "$i"))"
done
kf_model=$(params "$repo/graphs/gyro/correct.toml" kf | grep '^ *model = ')
sm_model=$(params "$repo/graphs/gyro/smooth.toml" smoother --set "rate.path=$work/a/gyro_corrected.csv" \
  --set "truth.path=$work/a/gyro_corrected.csv" | grep '^ *model = ')
[[ -n $kf_model && $kf_model == "$sm_model" ]] || fail "smooth.toml's smoother and correct.toml's kf have different models: $kf_model / $sm_model"

if [[ $failures -gt 0 ]]; then
  echo "--- run.sh output (seed 1)"
  cat "$work/a.log"
  echo "$failures failure(s)"
  exit 1
fi
echo "all gyro chain checks passed"
