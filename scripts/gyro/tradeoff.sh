#!/usr/bin/env bash
# The paper's trade-off between attenuation and adaptation, measured (graphs/gyro/README.md):
# graphs/gyro/tradeoff.toml under `sensorflow batch`, twice,
#
#   ekf      a grid of pseudo_model_ekf's measurement_variance x signal_variance_per_step
#   lowpass  the low-pass alone (with the temperature correction) at several cut-offs, the
#            reference any filter must beat
#
# then one row per run, static noise attenuation (dB) and the step's 10-90 % rise time among
# others, in OUTDIR/tradeoff.csv, and the figure OUTDIR/tradeoff.png (.svg).
#
#   scripts/gyro/tradeoff.sh [--quick] OUTDIR
#
# The calibration and offset model are OUTDIR's when scripts/gyro/run.sh wrote them there, else
# those kept in graphs/gyro. --quick: the 60 s test of run.sh --quick (use with its OUTDIR).
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
sf=${SENSORFLOW:-$repo/build/bin/sensorflow}
python=${PYTHON:-/usr/bin/python3}
graph=$repo/graphs/gyro/tradeoff.toml

quick=false
if [[ ${1:-} == --quick ]]; then
  quick=true
  shift
fi
[[ $# -eq 1 ]] || { echo "usage: $0 [--quick] OUTDIR" >&2; exit 2; }
[[ -x $sf ]] || { echo "$0: no sensorflow binary at $sf (build first, or set SENSORFLOW)" >&2; exit 2; }
mkdir -p "$1"
out=$(cd "$1" && pwd)

common=(-j 2 -q)
[[ -f $out/gyro_calibration.toml ]] && common+=(--set "thermal.calibration=$out/gyro_calibration.toml")
[[ -f $out/gyro_offset_model.toml ]] && common+=(--include "$out/gyro_offset_model.toml")
if $quick; then
  common+=(--set gyro.duration_s=60 --set gyro.step_time_s=30)
  for m in lowpass_metrics ekf_metrics; do
    common+=(--set "$m.window_s=5" --set "$m.transient_s=5" --set "$m.min_static_s=10"
             --set "$m.step_window_s=10")
  done
fi

r_values=1e-8,1e-7,1e-6,1e-5,1e-4
q_values=1e-8,1e-7,1e-6,1e-5,1e-4
cutoffs=(0.1 0.2 0.5 1 2 5 10 20)
taus=
for fc in "${cutoffs[@]}"; do
  taus+=${taus:+,}$(awk -v f="$fc" 'BEGIN { printf "%.6g", 1 / (2 * 3.141592653589793 * f) }')
done

echo "== EKF: measurement_variance {$r_values} x signal_variance_per_step {$q_values}"
"$sf" batch "$graph" --out "$out/tradeoff_ekf" "${common[@]}" \
  --sweep "ekf.measurement_variance=$r_values" --sweep "ekf.signal_variance_per_step=$q_values"
echo "== low-pass alone: cut-off {${cutoffs[*]}} Hz (tau_s {$taus})"
"$sf" batch "$graph" --out "$out/tradeoff_lowpass" "${common[@]}" --sweep "lp.tau_s=$taus"

# One row per run, columns picked from each summary.csv by name.
collect() {
  local summary=$1 chain=$2 metrics=$3
  awk -F, -v chain="$chain" -v m="$metrics" -v pi=3.141592653589793 '
    NR == 1 {
      for (i = 1; i <= NF; i++) col[$i] = i
      need = "status ekf.measurement_variance ekf.signal_variance_per_step lp.tau_s " \
             m ".noise_attenuation_db " m ".step1_rise_time_s " m ".step1_settling_time_s " \
             m ".drift_rms_estimate " m ".noise_std_estimate " m ".rms_error"
      n = split(need, names, " ")
      for (j = 1; j <= n; j++) if (!(names[j] in col)) col[names[j]] = 0
      next
    }
    function get(name) { return col[name] ? $col[name] : "" }
    {
      if (get("status") != "ok") { print "run failed: " $0 > "/dev/stderr"; bad = 1; next }
      tau = get("lp.tau_s")
      fc = tau == "" ? 2 : 1 / (2 * pi * tau)
      static_rms = sqrt(get(m ".drift_rms_estimate") ^ 2 + get(m ".noise_std_estimate") ^ 2)
      printf "%s,%.6g,%s,%s,%s,%s,%s,%s,%.6g,%s\n", chain, fc, get("ekf.measurement_variance"),
        get("ekf.signal_variance_per_step"), get(m ".noise_attenuation_db"),
        get(m ".step1_rise_time_s"), get(m ".step1_settling_time_s"),
        get(m ".drift_rms_estimate"), static_rms, get(m ".rms_error")
    }
    END { exit bad }' "$summary"
}
{
  echo "chain,cutoff_hz,measurement_variance,signal_variance_per_step,attenuation_db,rise_time_s,settling_time_s,residual_bias,static_rms_error,rms_error"
  collect "$out/tradeoff_ekf/summary.csv" ekf ekf_metrics
  collect "$out/tradeoff_lowpass/summary.csv" lowpass lowpass_metrics
} >"$out/tradeoff.csv"
echo "wrote $out/tradeoff.csv ($(($(wc -l <"$out/tradeoff.csv") - 1)) runs)"

if "$python" -c "import matplotlib" 2>/dev/null; then
  "$python" "$repo/scripts/gyro/figures.py" "$out" --tradeoff "$out/tradeoff.csv" --tradeoff-only
else
  echo "matplotlib is missing ($python; Debian: apt-get install python3-matplotlib): figure skipped"
fi
